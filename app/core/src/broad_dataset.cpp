// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/broad_dataset.h"

#include <matio.h>
#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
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
    if (!var)
        throw std::runtime_error(path + ": variable '" + name +
                                 "' is missing or cannot be read (the file is damaged)");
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

// Whether a zlib stream inflates to its end with its Adler-32 check intact (RFC 1950). matio
// does not check it, so a flipped bit in a compressed variable read as other numbers.
bool zlibStreamIsIntact(const unsigned char* data, std::size_t size) {
    z_stream z{};
    if (inflateInit(&z) != Z_OK) return false;
    z.next_in = const_cast<unsigned char*>(data);
    z.avail_in = static_cast<uInt>(size);
    std::vector<unsigned char> sink(1 << 16);
    int status = Z_OK;
    while (status == Z_OK) {
        z.next_out = sink.data();
        z.avail_out = static_cast<uInt>(sink.size());
        status = inflate(&z, Z_NO_FLUSH);
    }
    inflateEnd(&z);
    return status == Z_STREAM_END;
}

// A MATLAB 5 file is a 128-byte header and then elements, each an 8-byte tag (type, byte
// count) and its data (MAT-File Format, MathWorks, 2021, ch. 1): an element that claims more
// bytes than the file has left means the file was cut; a compressed element (type 15) must
// inflate with its check intact. Version 7.3 (HDF5) files are not walked.
void refuseTruncatedMat5(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::vector<unsigned char> header(128);
    if (!in.read(reinterpret_cast<char*>(header.data()), 128))
        throw std::runtime_error(path + ": shorter than a MATLAB file's 128-byte header (cut?)");
    const std::uint16_t version = static_cast<std::uint16_t>(header[124] | header[125] << 8);
    const bool little = header[126] == 'I' && header[127] == 'M';
    if (!little && !(header[126] == 'M' && header[127] == 'I')) return;  // not MAT 5: matio says
    if ((little ? version : static_cast<std::uint16_t>(version >> 8 | version << 8)) != 0x0100)
        return;
    in.seekg(0, std::ios::end);
    const std::uint64_t size = static_cast<std::uint64_t>(in.tellg());
    std::uint64_t at = 128;
    while (at + 8 <= size) {
        unsigned char tag[8];
        in.seekg(static_cast<std::streamoff>(at));
        in.read(reinterpret_cast<char*>(tag), 8);
        auto u32 = [&](int k) {
            return little ? std::uint32_t(tag[k] | tag[k + 1] << 8 | tag[k + 2] << 16 |
                                          std::uint32_t(tag[k + 3]) << 24)
                          : std::uint32_t(std::uint32_t(tag[k]) << 24 | tag[k + 1] << 16 |
                                          tag[k + 2] << 8 | tag[k + 3]);
        };
        const std::uint32_t type = u32(0), bytes = u32(4);
        const std::uint64_t padded = type == 15 ? bytes : (bytes + 7u) / 8u * 8u;  // 15: zlib
        if (at + 8 + bytes > size)
            throw std::runtime_error(path + ": the file is truncated: the element at byte " +
                                     std::to_string(at) + " needs " + std::to_string(bytes) +
                                     " bytes and the file ends after " +
                                     std::to_string(size - at - 8));
        if (type == 15) {
            std::vector<unsigned char> compressed(bytes);
            in.read(reinterpret_cast<char*>(compressed.data()), bytes);
            if (!zlibStreamIsIntact(compressed.data(), compressed.size()))
                throw std::runtime_error(path +
                                         ": the file is damaged: the compressed variable "
                                         "at byte " +
                                         std::to_string(at) + " fails its zlib check");
        }
        at += 8 + padded;
    }
}

// What a BROAD trial's sensors can have read: beyond it, the file is damaged (a flipped bit in
// an uncompressed exponent reads as 1e38).
void refuseImplausible(const Matrix& m, const std::string& path, const char* name, double limit,
                       const char* unit) {
    for (std::size_t r = 0; r < m.rows; ++r)
        for (std::size_t c = 0; c < m.cols; ++c) {
            const double v = m(r, c);
            if (!std::isfinite(v) || std::abs(v) > limit)
                throw std::runtime_error(
                    path + ": the file is damaged: " + name + " row " + std::to_string(r + 1) +
                    " column " + std::to_string(c + 1) + " is " + std::to_string(v) + " " + unit +
                    ", beyond any reading (|x| <= " + std::to_string(static_cast<int>(limit)) +
                    ")");
        }
}

}  // namespace

Session readBroadTrial(const std::string& path) {
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw std::runtime_error(path + ": cannot be opened: " + std::strerror(errno));
    }
    refuseTruncatedMat5(path);
    std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
    if (!mat) throw std::runtime_error(path + ": not a MATLAB file matio can read");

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
    refuseImplausible(acc, path, "imu_acc", 1000.0, "m/s^2");
    refuseImplausible(gyr, path, "imu_gyr", 100.0, "rad/s");
    refuseImplausible(mag, path, "imu_mag", 5000.0, "uT");
    for (std::size_t i = 0; i < n; ++i)
        if (movement(i, 0) != 0.0 && movement(i, 0) != 1.0)
            throw std::runtime_error(path + ": the file is damaged: movement row " +
                                     std::to_string(i + 1) + " is " +
                                     std::to_string(movement(i, 0)) + ", not 0 or 1");

    Session s;
    s.setMetadata("rate_hz", std::to_string(rate_hz));
    s.setMetadata("board", "BROAD myon aktos-t");
    s.setMetadata("frame", "earth NED (converted from the dataset's ENU), body = sensor axes");
    s.setMetadata("truth", "optical motion capture (the dataset's ground truth)");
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
