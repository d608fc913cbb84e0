// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/wizard/magnetometer_step.h"

#include "imuwb/wizard/counted.h"

#include <cmath>
#include <cstdio>

namespace imuwb::wizard {

MagnetometerStep::MagnetometerStep(const MagnetometerStepOptions& options) : options_(options) {}

void MagnetometerStep::clear() {
    kept_.clear();
    coverage_ = {};
    fit_.reset();
    refusal_.clear();
    last_fit_t_ = last_coverage_t_ = -1e300;
    without_reading_ = 0;
}

void MagnetometerStep::add(const std::vector<ImuSample>& raw) {
    bool changed = false;
    for (const ImuSample& s : raw) {
        if (!s.mag_uT.allFinite() || !s.acc_mps2.allFinite()) continue;
        if (!s.hasMagnetometerReading()) {
            ++without_reading_;
            continue;
        }
        if (!kept_.empty() && !(s.t_s > kept_.back().t_s)) continue;  // replayed again
        if (!kept_.empty() && s.t_s - kept_.back().t_s < options_.keep_interval_s) continue;
        kept_.push_back(s);
        changed = true;
    }
    if (kept_.size() > options_.max_samples) {
        std::size_t j = 0;
        for (std::size_t i = 0; i < kept_.size(); i += 2) kept_[j++] = kept_[i];
        kept_.resize(j);
    }
    if (!changed) return;
    const double t = kept_.back().t_s;
    if (std::abs(t - last_fit_t_) >= options_.refit_interval_s) {
        last_fit_t_ = t;
        refit();
    }
    // Four times per refit is often enough for the eye, and keeps a 1 kHz stream cheap.
    if (std::abs(t - last_coverage_t_) >= 0.25 * options_.refit_interval_s || last_fit_t_ == t) {
        last_coverage_t_ = t;
        updateCoverage();
    }
}

void MagnetometerStep::refit() {
    std::vector<Vec3> mag;
    mag.reserve(kept_.size());
    for (const ImuSample& s : kept_) mag.push_back(s.mag_uT);
    // The bootstrap (about 150 ms, magnetometer_fit.h) is for fits below 60 % coverage; a
    // step that cannot finish there needs none for its live refits, which run on the GUI
    // thread every second.
    calib::MagnetometerFitOptions fit_options;
    if (options_.coverage_goal_percent >= fit_options.bootstrap_below_coverage_percent)
        fit_options.bootstrap_runs = 0;
    try {
        fit_ = calib::fitMagnetometer(mag, fit_options);
        refusal_.clear();
    } catch (const calib::CalibrationRefused& e) {
        refusal_ = e.what();
    }
}

std::pair<Vec3, Eigen::Matrix3d> MagnetometerStep::normalisation() const {
    if (fit_)
        return {fit_->calibration.hard_iron_uT,
                fit_->calibration.soft_iron / fit_->calibration.field_norm_uT};
    // Before the first fit the raw directions: the hard iron of a usable board is smaller than
    // the field, so they are roughly right, where a centre guessed from a few samples' spread
    // would turn sensor noise into directions all round the sphere.
    double mean_norm = 0.0;
    for (const ImuSample& s : kept_) mean_norm += s.mag_uT.norm();
    mean_norm = std::max(1e-6, mean_norm / static_cast<double>(kept_.size()));
    return {Vec3::Zero(), Eigen::Matrix3d::Identity() / mean_norm};
}

std::vector<Vec3> MagnetometerStep::correctedPoints() const {
    std::vector<Vec3> out;
    if (kept_.empty()) return out;
    const auto [centre, matrix] = normalisation();
    out.reserve(kept_.size());
    for (const ImuSample& s : kept_) out.push_back(matrix * (s.mag_uT - centre));
    return out;
}

void MagnetometerStep::updateCoverage() {
    std::vector<Vec3> directions;
    directions.reserve(kept_.size());
    for (const Vec3& d : correctedPoints())
        if (d.norm() > 1e-9) directions.push_back(d.normalized());
    coverage_ = calib::sphereCoverage(directions);
}

double MagnetometerStep::progress() const {
    return std::min(1.0, coverage_.percentHit() / options_.coverage_goal_percent);
}

std::optional<double> MagnetometerStep::hardIronSigmaPercent() const {
    if (!fit_) return std::nullopt;
    const double sigma = fit_->calibration.hard_iron_sigma_uT.maxCoeff();
    if (!(sigma > 0.0)) return std::nullopt;
    return 100.0 * sigma / fit_->calibration.field_norm_uT;
}

bool MagnetometerStep::precise() const {
    const auto sigma = hardIronSigmaPercent();
    return sigma && *sigma <= options_.hard_iron_sigma_goal_pct;
}

bool MagnetometerStep::done() const {
    return coverage_.percentHit() >= options_.coverage_goal_percent && fit_ &&
           fit_->quality.passed && precise();
}

std::vector<std::string> MagnetometerStep::hints() const {
    std::vector<std::string> out;
    if (kept_.empty() && without_reading_ > 0)
        return {"no magnetometer readings: " + counted(without_reading_, "sample") +
                " so far, each with a zero field; a board without a magnetometer skips this step"};
    if (kept_.empty()) return {"turn the board slowly through every orientation"};
    if (done()) return {"coverage and fit are good: go on to the accelerometer"};
    for (const std::string& gap : coverage_.missingAxes("the earth's field")) out.push_back(gap);
    if (coverage_.percentHit() < options_.coverage_goal_percent)
        out.push_back("keep turning: " + std::to_string(coverage_.cellsHit()) +
                      " % of the sphere covered, the goal is " +
                      std::to_string(static_cast<int>(options_.coverage_goal_percent)) + " %");
    if (!refusal_.empty()) out.push_back("fit: " + refusal_);
    if (fit_ && !fit_->quality.passed) out.push_back("fit quality: " + fit_->quality.verdict);
    if (fit_ && !precise()) {
        char buf[160];
        if (const auto sigma = hardIronSigmaPercent())
            std::snprintf(buf, sizeof buf,
                          "keep turning to refine the fit: hard iron +/- %.2f %% of the field, "
                          "the goal is %.2f %%",
                          *sigma, options_.hard_iron_sigma_goal_pct);
        else
            std::snprintf(buf, sizeof buf,
                          "keep turning: the fit's precision cannot be computed yet (the goal is "
                          "+/- %.2f %% of the field)",
                          options_.hard_iron_sigma_goal_pct);
        out.push_back(buf);
    }
    return out;
}

}  // namespace imuwb::wizard
