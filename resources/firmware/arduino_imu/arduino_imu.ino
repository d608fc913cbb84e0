// SPDX-License-Identifier: GPL-3.0-or-later
// IMU Workbench native frames from an Arduino with an MPU-9250 (accelerometer, gyro and the
// AK8963 magnetometer) on I2C, 200 Hz, 921600 baud. No libraries beyond Wire.
// Copy ../imuwb_frame.h and ../imuwb_frame.c next to this file (the Arduino IDE compiles only
// the sketch's folder). Axes: the chip's are turned into the workbench's body frame FRD
// (x forward = chip x, y right = -chip y, z down = -chip z), so a flat board at rest reads
// acc z = -9.81 m/s^2 (docs/protocol.md).
#include <Wire.h>

extern "C" {
#include "imuwb_frame.h"
}

static const uint8_t MPU = 0x68, AK8963 = 0x0C;
static const float ACC_MPS2_PER_LSB = 9.80665f / 8192.0f;       // +-4 g
static const float GYRO_RADPS_PER_LSB = 0.0174532925f / 65.5f;  // +-500 deg/s
static const float MAG_UT_PER_LSB = 0.15f;                      // 16-bit output
static const uint32_t PERIOD_US = 5000;                         // 200 Hz

static void writeRegister(uint8_t device, uint8_t reg, uint8_t value) {
    Wire.beginTransmission(device);
    Wire.write(reg);
    Wire.write(value);
    Wire.endTransmission();
}

static void readRegisters(uint8_t device, uint8_t reg, uint8_t count, uint8_t* out) {
    Wire.beginTransmission(device);
    Wire.write(reg);
    Wire.endTransmission(false);
    Wire.requestFrom(device, count);
    for (uint8_t i = 0; i < count && Wire.available(); ++i) out[i] = Wire.read();
}

static imuwb_frame_sample sample;
static float mag_chip[3];
static uint32_t next_us;

void setup() {
    Serial.begin(921600);
    Wire.begin();
    Wire.setClock(400000);
    writeRegister(MPU, 0x6B, 0x00);     // wake up
    writeRegister(MPU, 0x1C, 0x08);     // accelerometer +-4 g
    writeRegister(MPU, 0x1B, 0x08);     // gyro +-500 deg/s
    writeRegister(MPU, 0x1A, 0x03);     // 41 Hz low-pass
    writeRegister(MPU, 0x37, 0x02);     // I2C bypass: the AK8963 on the main bus
    writeRegister(AK8963, 0x0A, 0x16);  // 16-bit, continuous 100 Hz
    next_us = micros();
}

void loop() {
    if ((int32_t)(micros() - next_us) < 0) return;
    next_us += PERIOD_US;
    uint8_t b[14];
    readRegisters(MPU, 0x3B, 14, b);  // acc, temperature, gyro: big-endian
    const int16_t ax = (b[0] << 8) | b[1], ay = (b[2] << 8) | b[3], az = (b[4] << 8) | b[5];
    const int16_t gx = (b[8] << 8) | b[9], gy = (b[10] << 8) | b[11], gz = (b[12] << 8) | b[13];
    uint8_t st1;
    readRegisters(AK8963, 0x02, 1, &st1);
    if (st1 & 0x01) {  // new magnetometer data; otherwise the last reading is held
        uint8_t m[7];  // x, y, z little-endian, then ST2 (reading it releases the data)
        readRegisters(AK8963, 0x03, 7, m);
        if (!(m[6] & 0x08)) {  // no magnetic overflow
            const int16_t mx = m[0] | (m[1] << 8), my = m[2] | (m[3] << 8), mz = m[4] | (m[5] << 8);
            // The AK8963's axes are the accelerometer's with x and y swapped and z reversed.
            mag_chip[0] = my * MAG_UT_PER_LSB;
            mag_chip[1] = mx * MAG_UT_PER_LSB;
            mag_chip[2] = -mz * MAG_UT_PER_LSB;
        }
    }
    sample.time_us = micros();
    sample.acc_mps2[0] = ax * ACC_MPS2_PER_LSB;
    sample.acc_mps2[1] = -ay * ACC_MPS2_PER_LSB;
    sample.acc_mps2[2] = -az * ACC_MPS2_PER_LSB;
    sample.gyro_radps[0] = gx * GYRO_RADPS_PER_LSB;
    sample.gyro_radps[1] = -gy * GYRO_RADPS_PER_LSB;
    sample.gyro_radps[2] = -gz * GYRO_RADPS_PER_LSB;
    sample.mag_uT[0] = mag_chip[0];
    sample.mag_uT[1] = -mag_chip[1];
    sample.mag_uT[2] = -mag_chip[2];
    uint8_t frame[IMUWB_FRAME_MAX_ENCODED];
    Serial.write(frame, imuwb_frame_encode(&sample, frame));
    ++sample.sequence;
}
