// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/bench_connections.h"

#include <stdexcept>

#include "imuwb/io/board_id.h"
#include "imuwb/protocol/decoder.h"

namespace imuwb::device {

namespace {
// What a serial port can be asked for (QSerialPort takes any rate the driver does).
constexpr qint32 kMinBaud = 1200, kMaxBaud = 12000000;
}  // namespace

BenchConnections::BenchConnections(QObject* parent) : QObject(parent) {}

BenchConnections::~BenchConnections() = default;

int BenchConnections::add(const QString& port, const QString& protocol, const QString& name,
                          qint32 baud) {
    if (port.trimmed().isEmpty()) throw std::invalid_argument("port: empty");
    for (const Board& b : boards_)
        if (b.port == port)
            throw std::invalid_argument("port: " + port.toStdString() + " is already open");
    if (baud < kMinBaud || baud > kMaxBaud)
        throw std::invalid_argument("baud: " + std::to_string(baud) + " is outside " +
                                    std::to_string(kMinBaud) + ".." + std::to_string(kMaxBaud));
    if (!name.isEmpty())
        if (const auto why = io::boardIdError(name.toStdString()))
            throw std::invalid_argument("board id: " + *why);
    Board b{port, protocol, name, std::make_unique<LiveSession>()};
    SerialSettings settings;
    settings.port = port;
    settings.baud = baud;
    b.session->open(settings, protocol.toStdString());  // throws for an unknown protocol
    boards_.push_back(std::move(b));
    emit changed();
    return count() - 1;
}

void BenchConnections::remove(int index) {
    at(index);                               // checks the index
    boards_.erase(boards_.begin() + index);  // the session closes its port and recording
    emit changed();
}

QString BenchConnections::boardId(int index) const {
    const Board& b = at(index);
    if (!b.name.isEmpty()) return b.name;
    return QString::fromStdString(b.session->statistics().device_identity);
}

const BenchConnections::Board& BenchConnections::at(int index) const {
    if (index < 0 || index >= count())
        throw std::out_of_range("board " + std::to_string(index) + " of " +
                                std::to_string(count()));
    return boards_[static_cast<std::size_t>(index)];
}

}  // namespace imuwb::device
