/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "imuwb_frame.h"

#include <string.h>

uint16_t imuwb_crc16_ccitt(const uint8_t* data, size_t length) {
    uint16_t crc = 0xFFFF;
    size_t i;
    int bit;
    for (i = 0; i < length; ++i) {
        crc ^= (uint16_t)(data[i] << 8);
        for (bit = 0; bit < 8; ++bit)
            crc = (crc & 0x8000) ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
    }
    return crc;
}

static size_t put_u32(uint8_t* p, uint32_t v) {
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
    return 4;
}

static size_t put_f32(uint8_t* p, float f) {
    uint32_t bits;
    memcpy(&bits, &f, 4);
    return put_u32(p, bits);
}

/* Consistent Overhead Byte Stuffing (Cheshire, Baker, IEEE/ACM ToN 7(2), 1999): no zero byte
 * inside the frame, so 0x00 delimits and a receiver resynchronises at the next zero. */
static size_t cobs_encode(const uint8_t* in, size_t length, uint8_t* out) {
    size_t read = 0, write = 1, code_at = 0;
    uint8_t code = 1;
    while (read < length) {
        if (in[read] == 0) {
            out[code_at] = code;
            code_at = write++;
            code = 1;
        } else {
            out[write++] = in[read];
            if (++code == 0xFF) {
                out[code_at] = code;
                code_at = write++;
                code = 1;
            }
        }
        ++read;
    }
    out[code_at] = code;
    return write;
}

size_t imuwb_frame_encode(const imuwb_frame_sample* s, uint8_t* out) {
    uint8_t payload[IMUWB_FRAME_PAYLOAD_SAMPLE_QUAT_TEMP];
    size_t n = 0;
    int i;
    uint16_t crc;
    payload[n++] = (uint8_t)(s->has_temperature ? (s->has_quat ? IMUWB_FRAME_TYPE_SAMPLE_QUAT_TEMP
                                                               : IMUWB_FRAME_TYPE_SAMPLE_TEMP)
                                                : (s->has_quat ? IMUWB_FRAME_TYPE_SAMPLE_QUAT
                                                               : IMUWB_FRAME_TYPE_SAMPLE));
    n += put_u32(payload + n, s->sequence);
    n += put_u32(payload + n, (uint32_t)(s->time_us & 0xFFFFFFFFu));
    n += put_u32(payload + n, (uint32_t)(s->time_us >> 32));
    for (i = 0; i < 3; ++i) n += put_f32(payload + n, s->acc_mps2[i]);
    for (i = 0; i < 3; ++i) n += put_f32(payload + n, s->gyro_radps[i]);
    for (i = 0; i < 3; ++i) n += put_f32(payload + n, s->mag_uT[i]);
    if (s->has_quat)
        for (i = 0; i < 4; ++i) n += put_f32(payload + n, s->quat_wxyz[i]);
    if (s->has_temperature) n += put_f32(payload + n, s->temperature_C);
    crc = imuwb_crc16_ccitt(payload, n);
    payload[n++] = (uint8_t)(crc & 0xFF);
    payload[n++] = (uint8_t)(crc >> 8);
    n = cobs_encode(payload, n, out);
    out[n++] = 0;
    return n;
}
