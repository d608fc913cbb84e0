/* SPDX-License-Identifier: GPL-3.0-or-later */
/* IMU Workbench native binary frame (docs/protocol.md): the encoder, C99, no dependencies, for
 * firmware and for the workbench's simulated board.
 * Wire: COBS(payload) 0x00, payload =
 *   u8 type (1: sample, 2: sample + reference quaternion, 3: sample + temperature, 4: sample +
 *   quaternion + temperature), u32 sequence, u64 board time [us], f32 acc[3] [m/s^2],
 *   f32 gyro[3] [rad/s], f32 mag[3] [uT], (types 2, 4) f32 quat[4] w x y z, (types 3, 4) f32
 *   the IMU's temperature [deg C], u16 CRC-16/CCITT-FALSE of everything before it;
 * all little-endian; body frame FRD, quaternion body to NED (the workbench's frames.h). */
#ifndef IMUWB_FRAME_H
#define IMUWB_FRAME_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define IMUWB_FRAME_TYPE_SAMPLE 1
#define IMUWB_FRAME_TYPE_SAMPLE_QUAT 2
#define IMUWB_FRAME_TYPE_SAMPLE_TEMP 3
#define IMUWB_FRAME_TYPE_SAMPLE_QUAT_TEMP 4
#define IMUWB_FRAME_PAYLOAD_SAMPLE 51      /* 1 + 4 + 8 + 36 + 2 */
#define IMUWB_FRAME_PAYLOAD_SAMPLE_QUAT 67 /* plus 16 */
#define IMUWB_FRAME_PAYLOAD_SAMPLE_TEMP 55 /* plus 4 */
#define IMUWB_FRAME_PAYLOAD_SAMPLE_QUAT_TEMP 71
/* COBS adds one byte per 254 and the delimiter one more. */
#define IMUWB_FRAME_MAX_ENCODED (IMUWB_FRAME_PAYLOAD_SAMPLE_QUAT_TEMP + 2)

typedef struct {
    uint32_t sequence;
    uint64_t time_us;
    float acc_mps2[3];
    float gyro_radps[3];
    float mag_uT[3];
    int has_quat;
    float quat_wxyz[4];
    /* Zero-initialise the struct (= {0}): firmware written before these existed sends no
     * temperature. */
    int has_temperature;
    float temperature_C;
} imuwb_frame_sample;

/* CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, not reflected; check("123456789") = 0x29B1. */
uint16_t imuwb_crc16_ccitt(const uint8_t* data, size_t length);

/* Encodes one sample into out (at least IMUWB_FRAME_MAX_ENCODED bytes), delimiter included;
 * returns the number of bytes written. */
size_t imuwb_frame_encode(const imuwb_frame_sample* sample, uint8_t* out);

#ifdef __cplusplus
}
#endif

#endif /* IMUWB_FRAME_H */
