// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The gyro step's Allan deviation plot (log-log, QCustomPlot): each axis's measured points
// and the fitted noise model's curve (gyro_noise_fit.h), so the user sees where white noise,
// the Gauss-Markov bump and the random walk dominate.

#include <QWidget>
#include <array>
#include <optional>
#include <vector>

#include "imuwb/calib/allan_deviation.h"
#include "imuwb/calib/gyro_noise_fit.h"

class QCustomPlot;

namespace imuwb::views {

class AllanPlot : public QWidget {
    Q_OBJECT
  public:
    explicit AllanPlot(QWidget* parent = nullptr);
    void setData(const std::array<std::vector<calib::AllanPoint>, 3>& points,
                 const std::optional<std::array<calib::GyroNoiseModel, 3>>& models);
    void clear();
    int pointCount() const;

  private:
    QCustomPlot* plot_;
};

}  // namespace imuwb::views
