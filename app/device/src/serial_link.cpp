// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/serial_link.h"

#include <QFileInfo>
#include <QMetaObject>
#include <QTimer>
#include <stdexcept>
#include <string>

#include "imuwb/device/link_pipeline.h"

namespace imuwb::device {

namespace {

// QSerialPort takes a name without a slash as one in /dev: a path relative to the working
// folder ("./ttyIMU", "links/imu") is made absolute first, so that it means what it says.
QString resolvedPort(const QString& port) {
    if (port.contains('/') && !port.startsWith('/')) return QFileInfo(port).absoluteFilePath();
    if (!port.contains('/') && QFileInfo::exists(port)) return QFileInfo(port).absoluteFilePath();
    return port;
}

// What happened, in words: QSerialPort's own text for a port whose other end went away is the
// errno of its last ioctl ("Inappropriate ioctl for device"), which says nothing.
QString reasonFor(QSerialPort::SerialPortError e, const QString& system_text, const QString& port) {
    // A read that fails because the device node (or the link to it) is gone is an unplug.
    if ((e == QSerialPort::ReadError || e == QSerialPort::ResourceError) &&
        !QFileInfo::exists(port))
        return "the device went away (unplugged: " + port + " no longer exists)";
    switch (e) {
        case QSerialPort::ResourceError:
            return "the device went away (unplugged, or closed by the other end)";
        case QSerialPort::DeviceNotFoundError:
            return "no such device";
        case QSerialPort::PermissionError:
            return "permission denied (" + system_text + ")";
        case QSerialPort::ReadError:
            return "read error: " + system_text;
        case QSerialPort::WriteError:
            return "write error: " + system_text;
        default:
            return system_text;
    }
}

// Why a port would not open, and what to try (what users of other tools stumble on).
QString openFailure(const QString& port, QSerialPort::SerialPortError e, const QString& text) {
    QString advice;
    if (e == QSerialPort::PermissionError)
        advice =
            "permission denied: add yourself to the dialout group (sudo usermod -aG dialout "
            "$USER) and log in again, or another program holds the port";
    else if (e == QSerialPort::DeviceNotFoundError || !QFileInfo::exists(port))
        advice =
            "no such device: check the cable and the path; imu-workbench-cli ports lists "
            "the serial ports (pseudo-terminals are not listed)";
    else if (text.contains("busy", Qt::CaseInsensitive))
        advice =
            "the port is busy: another program has it open (MotionCal, a serial monitor, "
            "ModemManager)";
    return "cannot open " + port + ": " + text + (advice.isEmpty() ? "" : " (" + advice + ")");
}

}  // namespace

void requireBaudInRange(long baud_bps) {
    if (baud_bps < kMinBaud_bps || baud_bps > kMaxBaud_bps)
        throw std::invalid_argument("baud: " + std::to_string(baud_bps) + " is outside " +
                                    std::to_string(kMinBaud_bps) + ".." +
                                    std::to_string(kMaxBaud_bps) + " bit/s");
}

SerialLink::SerialLink(SerialSettings settings) : settings_(std::move(settings)) {
    settings_.port = resolvedPort(settings_.port);
}

SerialLink::~SerialLink() = default;

void SerialLink::start() {
    port_ = new QSerialPort(this);
    retry_ = new QTimer(this);
    retry_->setInterval(1000);
    connect(retry_, &QTimer::timeout, this, &SerialLink::tryOpen);
    connect(port_, &QSerialPort::readyRead, this, [this] {
        const qint64 now = LinkPipeline::nowNs();
        const QByteArray bytes = port_->readAll();
        if (!bytes.isEmpty()) emit bytesReceived(bytes, now);
    });
    connect(port_, &QSerialPort::errorOccurred, this, [this](QSerialPort::SerialPortError e) {
        if (e == QSerialPort::NoError || e == QSerialPort::UnsupportedOperationError ||
            e == QSerialPort::TimeoutError)
            return;
        if (connected_) lost(reasonFor(e, port_->errorString(), settings_.port));
    });
    tryOpen();
}

void SerialLink::stop() {
    if (retry_) retry_->stop();
    if (port_ && port_->isOpen()) port_->close();
    if (connected_) {
        connected_ = false;
        emit stateChanged(false, "closed");
    }
}

void SerialLink::send(QByteArray bytes) {
    if (connected_ && port_->isOpen()) {
        port_->write(bytes);
        port_->flush();
    }
}

void SerialLink::tryOpen() {
    port_->setPortName(settings_.port);
    port_->setBaudRate(settings_.baud);
    port_->setDataBits(settings_.data_bits);
    port_->setParity(settings_.parity);
    port_->setStopBits(QSerialPort::OneStop);
    port_->setFlowControl(QSerialPort::NoFlowControl);
    if (!port_->open(QIODevice::ReadWrite)) {
        const QString why = openFailure(settings_.port, port_->error(), port_->errorString());
        port_->clearError();
        if (!retry_->isActive()) {
            retry_->start();
            emit stateChanged(false, why);
        }
        return;
    }
    if (settings_.dtr) port_->setDataTerminalReady(true);  // a pty says "unsupported": fine
    // What waited in the port's queue before it opened (a board that wrote on with no reader,
    // the rest of a stream before an unplug) is of no known time: taken as the first read, a
    // clockless stream's samples were stamped 1 us apart and a board clock's spanned minutes
    // before the recording began. The stream is taken from now on.
    port_->clear(QSerialPort::Input);
    port_->clearError();
    retry_->stop();
    connected_ = true;
    emit stateChanged(true, {});
}

void SerialLink::lost(const QString& reason) {
    connected_ = false;
    port_->close();
    port_->clearError();
    emit stateChanged(false, reason);
    retry_->start();
}

SerialLinkThread::SerialLinkThread(SerialSettings settings)
    : link_(new SerialLink(std::move(settings))) {
    link_->moveToThread(&thread_);
    QObject::connect(&thread_, &QThread::finished, link_, &QObject::deleteLater);
}

void SerialLinkThread::start() {
    thread_.start();
    QMetaObject::invokeMethod(link_, &SerialLink::start, Qt::QueuedConnection);
}

SerialLinkThread::~SerialLinkThread() {
    if (!thread_.isRunning()) {
        // Never started (a recording refused before its start): no event loop would take the
        // blocking call below, which then waited for ever.
        delete link_;
        return;
    }
    QMetaObject::invokeMethod(link_, &SerialLink::stop, Qt::BlockingQueuedConnection);
    thread_.quit();
    thread_.wait();
}

}  // namespace imuwb::device
