// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A serial port in its own thread (QSerialPort): opens the port, delivers the bytes with their
// arrival time (LinkPipeline::nowNs), and on unplug or a read error reports "disconnected"
// with the reason and retries every second until the device is back. DTR is switched on
// (some boards wait for it); on a pseudo-terminal that fails with UnsupportedOperationError,
// which is not fatal. Pseudo-terminals are not in QSerialPortInfo's list: a typed path works.

#include <QByteArray>
#include <QObject>
#include <QSerialPort>
#include <QString>
#include <QThread>
#include <memory>

class QTimer;

namespace imuwb::device {

// The line speeds a port can be asked for [bit/s]: termios' lowest (B50) to the fastest
// USB-serial bridges (FTDI FT232H, 12 Mbit/s); QSerialPort takes any rate the driver does.
inline constexpr qint32 kMinBaud_bps = 50, kMaxBaud_bps = 12000000;
// Throws std::invalid_argument ("baud: N is outside 50..12000000 bit/s") for a rate outside.
void requireBaudInRange(long baud_bps);

struct SerialSettings {
    QString port;
    qint32 baud = 921600;
    QSerialPort::DataBits data_bits = QSerialPort::Data8;
    QSerialPort::Parity parity = QSerialPort::NoParity;
    bool dtr = true;
};

// Lives in the thread SerialLinkThread gives it; talk to it through signals and queued calls.
class SerialLink : public QObject {
    Q_OBJECT
  public:
    explicit SerialLink(SerialSettings settings);
    ~SerialLink() override;

  public slots:
    void start();
    void stop();
    // Bytes to the board (MotionCal's calibration packet); dropped when not connected.
    void send(QByteArray bytes);

  signals:
    void bytesReceived(QByteArray bytes, qint64 host_ns);
    // connected, and why not when not ("cannot open /dev/ttyUSB0: ...", "device removed").
    void stateChanged(bool connected, QString reason);

  private:
    void tryOpen();
    void lost(const QString& reason);
    SerialSettings settings_;
    QSerialPort* port_ = nullptr;
    QTimer* retry_ = nullptr;
    bool connected_ = false;
};

// The link and its thread, started and stopped together.
class SerialLinkThread {
  public:
    explicit SerialLinkThread(SerialSettings settings);
    ~SerialLinkThread();
    SerialLink* link() const { return link_; }
    void start();

  private:
    QThread thread_;
    SerialLink* link_;
};

}  // namespace imuwb::device
