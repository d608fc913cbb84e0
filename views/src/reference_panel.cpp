// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/reference_panel.h"

#include <QComboBox>
#include <QFormLayout>
#include <QLabel>
#include <QPushButton>
#include <QSerialPortInfo>
#include <QSettings>
#include <QTimer>

#include "imuwb/device/reference_device.h"

namespace imuwb::views {

ReferencePanel::ReferencePanel(device::ReferenceDevice& reference, QWidget* parent)
    : QWidget(parent), reference_(reference) {
    auto* form = new QFormLayout(this);
    QSettings settings;
    port_ = new QComboBox(this);
    port_->setEditable(true);
    for (const QSerialPortInfo& p : QSerialPortInfo::availablePorts())
        port_->addItem(p.systemLocation());
    port_->setCurrentText(settings.value("reference/port", "").toString());
    port_->setToolTip(
        "the reference device's port: an Xsens or VectorNav unit, an autopilot "
        "strapped to the board, or a second board");
    baud_ = new QComboBox(this);
    for (const int b : {9600, 57600, 115200, 230400, 460800, 921600})
        baud_->addItem(QString::number(b));
    baud_->setCurrentText(settings.value("reference/baud", "115200").toString());
    protocol_ = new QComboBox(this);
    protocol_->addItems({"auto", "vectornav", "xsens", "ximu3", "mavlink", "native"});
    protocol_->setCurrentText(settings.value("reference/protocol", "auto").toString());
    protocol_->setToolTip(
        "the reference's attitude: VectorNav $VNYPR/$VNQTN/$VNYMR/$VNQMR, Xsens "
        "MTData2, x-IMU3 Q messages (in NWU, the device's default axes convention), MAVLink "
        "ATTITUDE(_QUATERNION), or native type 2");
    connect_ = new QPushButton("Connect reference", this);
    connect(connect_, &QPushButton::clicked, this, [this] { toggle(true); });
    state_ = new QLabel("not connected", this);
    state_->setWordWrap(true);
    rate_ = new QLabel("-", this);
    alignment_ = new QLabel(reference_.alignmentText(), this);
    alignment_->setObjectName("referenceAlignment");
    alignment_->setWordWrap(true);
    alignment_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    alignment_->setToolTip(
        "clock: reference time minus board time, and its drift; mounting: the reference's axes "
        "turned into the board's; heading: between the two earth frames. Estimated from the two "
        "devices' angular rates every 2 s over the last 60 s; turn them together about at least "
        "two axes");
    form->addRow("Port", port_);
    form->addRow("Baud", baud_);
    form->addRow("Protocol", protocol_);
    form->addRow(connect_);
    form->addRow("State", state_);
    form->addRow("Rate", rate_);
    form->addRow("Alignment", alignment_);
    connect(&reference_, &device::ReferenceDevice::alignmentChanged, alignment_, &QLabel::setText);
    connect(
        &reference_, &device::ReferenceDevice::connectionChanged, this,
        [this](bool up, const QString& why) {
            state_->setText(up ? "connected to " + reference_.port()
                               : (reference_.isOpen() ? "retrying: " + why : "not connected"));
            connect_->setText(reference_.isOpen() ? "Disconnect reference" : "Connect reference");
        });
    auto* timer = new QTimer(this);
    connect(timer, &QTimer::timeout, this, &ReferencePanel::refresh);
    timer->start(500);
}

void ReferencePanel::connectTo(const QString& port, const QString& protocol) {
    port_->setCurrentText(port);
    protocol_->setCurrentText(protocol);
    if (reference_.isOpen()) reference_.close();
    toggle(false);
}

QString ReferencePanel::alignmentText() const { return alignment_->text(); }
QString ReferencePanel::stateText() const { return state_->text(); }

void ReferencePanel::toggle(bool remember) {
    if (reference_.isOpen()) {
        reference_.close();
        return;
    }
    const QString port = port_->currentText().trimmed();
    if (port.isEmpty()) {
        state_->setText("not connected: give the reference's port");
        return;
    }
    device::SerialSettings s;
    s.port = port;
    s.baud = baud_->currentText().toInt();
    try {
        reference_.open(s, protocol_->currentText().toStdString());
    } catch (const std::exception& e) {
        state_->setText(QString("not connected: ") + e.what());
        return;
    }
    if (remember) {
        QSettings settings;
        settings.setValue("reference/port", port);
        settings.setValue("reference/baud", baud_->currentText());
        settings.setValue("reference/protocol", protocol_->currentText());
    }
    connect_->setText("Disconnect reference");
    state_->setText("connecting to " + port);
}

void ReferencePanel::refresh() {
    if (!reference_.isOpen()) {
        rate_->setText("-");
        return;
    }
    const device::LinkStatistics s = reference_.statistics();
    rate_->setText(
        QString("%1 /s, %2 lost, %3 rejected%4")
            .arg(s.samples_per_s, 0, 'f', 0)
            .arg(s.samples_lost)
            .arg(s.rejected_frames)
            .arg(s.protocol.empty() ? QString() : " (" + QString::fromStdString(s.protocol) + ")"));
}

}  // namespace imuwb::views
