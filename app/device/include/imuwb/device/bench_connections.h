// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The bench's further boards (issue 16, points 1 and 6): beside the main window's session, any
// number of boards, each its own LiveSession (its port in its own thread, its own decoder,
// statistics, recorder, calibration and filters), so that several boards are calibrated at once,
// each on its own stream and saved under its own identity.

#include <QObject>
#include <QString>
#include <memory>
#include <vector>

#include "imuwb/device/live_session.h"

namespace imuwb::device {

class BenchConnections : public QObject {
    Q_OBJECT
  public:
    explicit BenchConnections(QObject* parent = nullptr);
    ~BenchConnections() override;

    // Opens `port` with `protocol` ("auto" or a decoder's name) at `baud` (requireBaudInRange,
    // serial_link.h); the board's id is `name` when given (1 to 64 of A-Z a-z 0-9 . _ - :), else
    // the identity its stream sends (Decoder::deviceIdentity). Throws std::invalid_argument, naming
    // the input, for an empty or already open port, an unknown protocol, a baud rate or name out of
    // range; nothing is added then. Returns the board's index.
    int add(const QString& port, const QString& protocol, const QString& name = {},
            qint32 baud = 921600);
    // Closes the board's port (and its recording) and drops it; later indices move down.
    void remove(int index);
    int count() const { return static_cast<int>(boards_.size()); }
    LiveSession& session(int index) { return *at(index).session; }
    QString port(int index) const { return at(index).port; }
    QString protocol(int index) const { return at(index).protocol; }
    // The name given, else the identity the stream sent, else "" (not known yet).
    QString boardId(int index) const;
    // Whether boardId() came from the stream.
    bool idFromStream(int index) const { return at(index).name.isEmpty(); }
    // "" while the port is open, else why not (the link's reason: it did not open, it went
    // away and is being retried).
    QString linkProblem(int index) const { return at(index).problem; }

  signals:
    void changed();

  private:
    struct Board {
        QString port, protocol, name;
        QString problem;
        std::unique_ptr<LiveSession> session;
    };
    const Board& at(int index) const;
    std::vector<Board> boards_;
};

}  // namespace imuwb::device
