// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <QFile>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace imuwb::io {

namespace {

std::runtime_error failure(const std::string& path, const std::string& what, int error) {
    return std::runtime_error(path + ": " + what + ": " + std::strerror(error));
}

// Every byte or an exception; EINTR retried, a short write continued.
void writeAll(int fd, std::string_view contents, const std::string& path) {
    const char* p = contents.data();
    std::size_t left = contents.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw failure(path, "write failed", n < 0 ? errno : ENOSPC);
        p += n;
        left -= static_cast<std::size_t>(n);
    }
}

void writeInPlace(const std::string& path, std::string_view contents) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw failure(path, "cannot open for writing", errno);
    try {
        writeAll(fd, contents, path);
        // A terminal or a pipe cannot be synced (EINVAL, EROFS); anything else is a failure.
        if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS)
            throw failure(path, "could not complete the write", errno);
    } catch (...) {
        ::close(fd);
        throw;
    }
    if (::close(fd) != 0) throw failure(path, "could not complete the write", errno);
}

}  // namespace

std::string readWholeFile(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw std::runtime_error(path + ": is a folder, not a file");
    QFile f(QString::fromStdString(path));
    if (!f.open(QIODevice::ReadOnly))
        throw std::runtime_error(path +
                                 ": cannot open for reading: " + f.errorString().toStdString());
    const QByteArray bytes = f.readAll();
    if (f.error() != QFileDevice::NoError)
        throw std::runtime_error(path + ": read error: " + f.errorString().toStdString());
    return bytes.toStdString();
}

void writeFileAtomically(const std::string& path, std::string_view contents) {
    if (path.empty()) throw std::runtime_error("the output path is empty");
    struct stat target {};
    const bool exists = ::stat(path.c_str(), &target) == 0;
    if (exists && S_ISDIR(target.st_mode))
        throw std::runtime_error(path + ": is a folder; give a file name");
    if (exists && !S_ISREG(target.st_mode)) return writeInPlace(path, contents);

    const std::filesystem::path p(path);
    const std::string folder = p.parent_path().empty() ? "." : p.parent_path().string();
    std::string temporary = folder + "/." + p.filename().string() + ".XXXXXX";
    const int fd = ::mkstemp(temporary.data());
    if (fd < 0) throw failure(path, "cannot create a file in " + folder, errno);
    try {
        writeAll(fd, contents, path);
        // The target's permissions, or those a new file gets (0666 less the umask).
        mode_t mode = target.st_mode & 07777;
        if (!exists) {
            const mode_t mask = ::umask(0);
            ::umask(mask);
            mode = 0666 & ~mask;
        }
        if (::fchmod(fd, mode) != 0) throw failure(path, "cannot set permissions", errno);
        if (::fsync(fd) != 0) throw failure(path, "could not complete the write", errno);
        if (::close(fd) != 0) {
            const int error = errno;
            ::unlink(temporary.c_str());
            throw failure(path, "could not complete the write", error);
        }
    } catch (...) {
        ::close(fd);
        ::unlink(temporary.c_str());
        throw;
    }
    if (::rename(temporary.c_str(), path.c_str()) != 0) {
        const int error = errno;
        ::unlink(temporary.c_str());
        throw failure(path, "cannot replace the file", error);
    }
    // The rename is durable only once the folder is.
    const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir < 0) throw failure(path, "cannot open its folder to sync it", errno);
    const int synced = ::fsync(dir);
    const int error = errno;
    ::close(dir);
    if (synced != 0 && error != EINVAL) throw failure(path, "could not sync its folder", error);
}

void refuseOutputOverInput(const std::string& output, const std::vector<std::string>& inputs) {
    struct stat out {};
    if (::stat(output.c_str(), &out) != 0 || !S_ISREG(out.st_mode)) return;
    for (const std::string& input : inputs) {
        struct stat in {};
        if (::stat(input.c_str(), &in) == 0 && in.st_dev == out.st_dev && in.st_ino == out.st_ino)
            throw std::runtime_error(output + ": is the input " + input +
                                     "; writing it would destroy the input: give another -o");
    }
}

}  // namespace imuwb::io
