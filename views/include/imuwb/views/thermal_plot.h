// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The temperature step's plot (QCustomPlot): each gyro axis's bias against temperature, one
// dot per 0.5 K bin as the recording grows (temperature_step.h), and the fitted polynomials
// over their calibrated range once the fit is done (thermal_fit.h), in deg/s.

#include <QWidget>
#include <optional>
#include <vector>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/wizard/temperature_step.h"

class QCustomPlot;

namespace imuwb::views {

class ThermalPlot : public QWidget {
    Q_OBJECT
  public:
    explicit ThermalPlot(QWidget* parent = nullptr);
    void setData(const std::vector<wizard::TemperatureStep::Bin>& bins,
                 const std::optional<calib::ThermalCalibration>& fit);
    void clear();
    int binCount() const;
    int curvePointCount() const;

  private:
    QCustomPlot* plot_;
};

}  // namespace imuwb::views
