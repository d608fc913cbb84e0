// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/atomic_file.h"

#include <QFile>
#include <QSaveFile>
#include <stdexcept>

namespace imuwb::io {

std::string readWholeFile(const std::string& path) {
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
    QSaveFile f(QString::fromStdString(path));
    if (!f.open(QIODevice::WriteOnly))
        throw std::runtime_error(path +
                                 ": cannot open for writing: " + f.errorString().toStdString());
    const auto size = static_cast<qint64>(contents.size());
    if (f.write(contents.data(), size) != size) {
        const std::string reason = f.errorString().toStdString();
        f.cancelWriting();
        throw std::runtime_error(path + ": write failed: " + reason);
    }
    if (!f.commit())
        throw std::runtime_error(
            path + ": could not complete the write: " + f.errorString().toStdString());
}

}  // namespace imuwb::io
