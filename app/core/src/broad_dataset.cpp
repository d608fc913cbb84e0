// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/broad_dataset.h"

#include <matio.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

namespace imuwb::io {

namespace {

struct MatCloser {
    void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
    void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

template <class T>
void copyAs(const void* data, std::size_t n, std::vector<double>& out) {
    const T* p = static_cast<const T*>(data);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
}

// A real numeric matrix, column-major as MATLAB stores it.
struct Matrix {
    std::size_t rows = 0, cols = 0;
    std::vector<double> values;
    double operator()(std::size_t r, std::size_t c) const { return values[c * rows + r]; }
};

Matrix readMatrix(mat_t* mat, const std::string& path, const char* name) {
    std::unique_ptr<matvar_t, VarFreer> var(Mat_VarRead(mat, name));
    if (!var) throw std::runtime_error(path + ": variable '" + name + "' is missing");
    if (var->rank != 2 || var->isComplex)
        throw std::runtime_error(path + ": variable '" + name + "' is not a real 2-D matrix");
    Matrix m;
    m.rows = var->dims[0];
    m.cols = var->dims[1];
    const std::size_t n = m.rows * m.cols;
    m.values.resize(n);
    if (n > 0 && !var->data)
        throw std::runtime_error(path + ": variable '" + name + "' has no data");
    switch (var->class_type) {
        case MAT_C_DOUBLE:
            copyAs<double>(var->data, n, m.values);
            break;
        case MAT_C_SINGLE:
            copyAs<float>(var->data, n, m.values);
            break;
        case MAT_C_UINT8:
            copyAs<std::uint8_t>(var->data, n, m.values);
            break;
        case MAT_C_INT8:
            copyAs<std::int8_t>(var->data, n, m.values);
            break;
        case MAT_C_UINT16:
            copyAs<std::uint16_t>(var->data, n, m.values);
            break;
        case MAT_C_INT16:
            copyAs<std::int16_t>(var->data, n, m.values);
            break;
        case MAT_C_UINT32:
            copyAs<std::uint32_t>(var->data, n, m.values);
            break;
        case MAT_C_INT32:
            copyAs<std::int32_t>(var->data, n, m.values);
            break;
        default:
            throw std::runtime_error(path + ": variable '" + name + "' is not numeric");
    }
    return m;
}

void requireShape(const Matrix& m, const std::string& path, const char* name, std::size_t rows,
                  std::size_t cols) {
    if (m.rows != rows || m.cols != cols)
        throw std::runtime_error(path + ": variable '" + name + "' is " + std::to_string(m.rows) +
                                 " x " + std::to_string(m.cols) + ", expected " +
                                 std::to_string(rows) + " x " + std::to_string(cols));
}

}  // namespace

Session readBroadTrial(const std::string& path) {
    std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
    if (!mat) throw std::runtime_error(path + ": cannot open as a MATLAB file");

    const Matrix rate = readMatrix(mat.get(), path, "sampling_rate");
    requireShape(rate, path, "sampling_rate", 1, 1);
    const double rate_hz = rate(0, 0);
    if (!(rate_hz > 0.0 && rate_hz < 1e5))
        throw std::runtime_error(path + ": sampling_rate " + std::to_string(rate_hz) +
                                 " Hz is not plausible");
    const Matrix acc = readMatrix(mat.get(), path, "imu_acc");
    const std::size_t n = acc.rows;
    if (n == 0) throw std::runtime_error(path + ": imu_acc has no samples");
    requireShape(acc, path, "imu_acc", n, 3);
    const Matrix gyr = readMatrix(mat.get(), path, "imu_gyr");
    requireShape(gyr, path, "imu_gyr", n, 3);
    const Matrix mag = readMatrix(mat.get(), path, "imu_mag");
    requireShape(mag, path, "imu_mag", n, 3);
    const Matrix quat = readMatrix(mat.get(), path, "opt_quat");
    requireShape(quat, path, "opt_quat", n, 4);
    const Matrix movement = readMatrix(mat.get(), path, "movement");
    requireShape(movement, path, "movement", n, 1);

    Session s;
    s.setMetadata("rate_hz", std::to_string(rate_hz));
    s.setMetadata("board", "BROAD myon aktos-t");
    s.setMetadata("frame", "earth NED (converted from the dataset's ENU), body = sensor axes");
    s.setMetadata("source", "BROAD trial " + std::filesystem::path(path).filename().string() +
                                " (Laidig et al. 2021, CC BY 4.0)");
    s.samples.resize(n);
    s.truth.resize(n);
    s.scored.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        ImuSample& smp = s.samples[i];
        smp.t_s = static_cast<double>(i) / rate_hz;
        smp.acc_mps2 = Vec3(acc(i, 0), acc(i, 1), acc(i, 2));
        smp.gyro_radps = Vec3(gyr(i, 0), gyr(i, 1), gyr(i, 2));
        smp.mag_uT = Vec3(mag(i, 0), mag(i, 1), mag(i, 2));
        const Quat q_enu(quat(i, 0), quat(i, 1), quat(i, 2), quat(i, 3));
        s.truth[i] = isMissing(q_enu) || q_enu.norm() < 0.5 ? missingAttitude() : enuToNed(q_enu);
        s.scored[i] = movement(i, 0) != 0.0;
    }
    return s;
}

}  // namespace imuwb::io
