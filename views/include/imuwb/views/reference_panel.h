// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The reference device's dock (issue 16): a second port with its own protocol, connected beside
// the board's, its live statistics, and the alignment (reference_device.h) as numbers, or why
// there is none yet. The attitude plots then show the board's filter against the aligned
// reference, as the paper's Fig. 2.

#include <QWidget>

class QComboBox;
class QLabel;
class QPushButton;

namespace imuwb::device {
class ReferenceDevice;
}

namespace imuwb::views {

class ReferencePanel : public QWidget {
    Q_OBJECT
  public:
    ReferencePanel(device::ReferenceDevice& reference, QWidget* parent = nullptr);
    // Fills in the port and the protocol and connects (the demo's simulated reference, whose
    // pseudo-terminal goes with the demo: not remembered as the reference's port).
    void connectTo(const QString& port, const QString& protocol);
    QString alignmentText() const;
    QString stateText() const;

  private:
    void toggle(bool remember);
    void refresh();
    device::ReferenceDevice& reference_;
    QComboBox *port_ = nullptr, *protocol_ = nullptr, *baud_ = nullptr;
    QPushButton* connect_ = nullptr;
    QLabel *state_ = nullptr, *rate_ = nullptr, *alignment_ = nullptr;
};

}  // namespace imuwb::views
