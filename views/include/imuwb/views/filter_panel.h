// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The filter panel: the main filter and an optional second one run side by side on the same
// stream (the paper's experiment 2), and a table of the selected filter's parameters
// (ekf_parameters.h: beta per axis, the noise weights, the robust variant's gates) whose edits
// take effect from the next sample. The panel edits every filter bank it is given (the live
// stream's and the replay's) the same way, so both always run the same filters. Below the
// table it says what each filter has learned of the board (gyro bias, the magnetometer's delay,
// the gyro's scale) as of the last batch shown.

#include <QWidget>
#include <array>
#include <optional>
#include <vector>

#include "imuwb/device/filter_bank.h"

class QComboBox;
class QTableWidget;
class QButtonGroup;
class QLabel;
class QPushButton;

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
    // What the filters have learned as of a batch (LiveBatch::learned); an empty batch's
    // nothing leaves the last words shown.
    void showLearned(const std::array<std::optional<device::LearnedState>, 2>& learned);
    // The words shown: "" until a batch with a learned state has been shown since the filters
    // last changed.
    QString learnedText() const;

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
    QLabel* learned_ = nullptr;
    QPushButton* profile_noise_ = nullptr;
    bool filling_ = false;
};

}  // namespace imuwb::views
