// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The filter panel: the main filter and an optional second one run side by side on the same
// stream (the paper's experiment 2), and a table of the selected filter's parameters
// (ekf_parameters.h: beta per axis, the noise weights, the robust variant's gates) whose edits
// take effect from the next sample. The panel edits every filter bank it is given (the live
// stream's and the replay's) the same way, so both always run the same filters.

#include <QWidget>
#include <vector>

class QComboBox;
class QTableWidget;
class QButtonGroup;
class QLabel;
class QPushButton;

namespace imuwb::device {
class FilterBank;
}

namespace imuwb::views {

class FilterPanel : public QWidget {
    Q_OBJECT
  public:
    FilterPanel(std::vector<device::FilterBank*> banks, QWidget* parent = nullptr);
    // Throws std::invalid_argument for an unknown filter; "" switches the comparison off.
    void setFilter(int slot, const QString& name);
    QString filterName(int slot) const;
    // Sets a parameter of the slot's EKF ("name", value in the table's unit); false with the
    // reason shown when the slot holds no EKF or the name is unknown.
    bool setParameter(int slot, const QString& name, double value);
    double parameter(int slot, const QString& name) const;
    // Sets the slot's gyro noise and bias parameters from the applied calibration profile's
    // noise model (ekf_gyro_noise.h); false with the reason shown without one.
    bool useProfileGyroNoise(int slot);
    // After the calibration profile changed: whether there is a noise model to use.
    void calibrationChanged();

  signals:
    // After any change: a replay runs its filters again.
    void changed();

  private:
    void fillTable();
    int editedSlot() const;
    std::vector<device::FilterBank*> banks_;
    QComboBox *main_ = nullptr, *comparison_ = nullptr;
    QButtonGroup* edited_ = nullptr;
    QTableWidget* table_ = nullptr;
    QLabel* status_ = nullptr;
    QPushButton* profile_noise_ = nullptr;
    bool filling_ = false;
};

}  // namespace imuwb::views
