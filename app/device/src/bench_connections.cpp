// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/bench_connections.h"

#include <stdexcept>

#include "imuwb/io/board_id.h"
#include "imuwb/protocol/decoder.h"

namespace imuwb::device {

BenchConnections::BenchConnections(QObject* parent) : QObject(parent) {}

BenchConnections::~BenchConnections() {
    // A session says "closed" as it goes: not to a list that is going too.
    for (Board& b : boards_) b.session->disconnect(this);
}

int BenchConnections::add(const QString& port, const QString& protocol, const QString& name,
                          qint32 baud) {
    if (port.trimmed().isEmpty()) throw std::invalid_argument("port: empty");
    for (const Board& b : boards_)
        if (b.port == port)
            throw std::invalid_argument("port: " + port.toStdString() + " is already open");
    requireBaudInRange(baud);
    if (!name.isEmpty())
        if (const auto why = io::boardIdError(name.toStdString()))
            throw std::invalid_argument("board id: " + *why);
    Board b{port, protocol, name, {}, std::make_unique<LiveSession>()};
    LiveSession* session = b.session.get();
    connect(session, &LiveSession::connectionChanged, this,
            [this, session](bool up, const QString& why) {
                for (Board& board : boards_)
                    if (board.session.get() == session) board.problem = up ? QString() : why;
                emit changed();
            });
    SerialSettings settings;
    settings.port = port;
    settings.baud = baud;
    session->open(settings, protocol.toStdString());  // throws for an unknown protocol
    boards_.push_back(std::move(b));
    emit changed();
    return count() - 1;
}

void BenchConnections::remove(int index) {
    at(index);  // checks the index
    // Out of the list before it goes: a closing session says so, and the list must be whole.
    std::unique_ptr<LiveSession> session =
        std::move(boards_[static_cast<std::size_t>(index)].session);
    boards_.erase(boards_.begin() + index);
    session->disconnect(this);
    session.reset();  // closes its port and its recording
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
