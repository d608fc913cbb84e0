// SPDX-License-Identifier: GPL-3.0-or-later
// Whether the calibration's sigmas are honest: over many seeds, each parameter's error against
// the simulator's truth divided by its sigma (a z-score). Honest sigmas give z-scores with an
// RMS near 1 and 0.3 % beyond 3; printed per parameter and over all of them. The accelerometer
// from the raw board's `six-pose` session; the magnetometer's alignment from its `tumble`, with
// that accelerometer calibration (the bench workflow of calibration_accuracy.cpp).
//   build/bin/calibration_sigma_coverage [SEEDS=30] [DURATION_S]   (docs/calibration.md;
//   a shorter session has fewer poses: 45 s gives 8, fitted with six parameters)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "imuwb/calib/calibration_run.h"
#include "imuwb/calib/still_detection.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

struct ZScores {
    const char* name;
    std::vector<double> z;
};

void printTable(const std::vector<ZScores>& rows) {
    std::printf(
        "| parameter | z-scores | mean z | RMS of z | beyond 3 sigma |\n|---|---|---|---|---|\n");
    std::vector<double> all;
    const auto line = [](const char* name, const std::vector<double>& z) {
        double sum = 0.0, sum2 = 0.0;
        int beyond = 0;
        for (const double v : z) {
            sum += v;
            sum2 += v * v;
            beyond += std::abs(v) > 3.0;
        }
        const double n = static_cast<double>(z.size());
        std::printf("| %s | %zu | %.2f | %.2f | %d (%.1f %%) |\n", name, z.size(), sum / n,
                    std::sqrt(sum2 / n), beyond, 100.0 * beyond / static_cast<double>(z.size()));
    };
    for (const ZScores& r : rows) {
        if (r.z.empty()) continue;
        line(r.name, r.z);
        all.insert(all.end(), r.z.begin(), r.z.end());
    }
    if (!all.empty()) line("all", all);
    std::printf("\n");
}

void add(ZScores& row, double value, double true_value, double sigma) {
    if (sigma > 0.0) row.z.push_back((value - true_value) / sigma);
}

sim::SimulatedSession simulate(const char* scenario, int seed, double duration_s) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.sensor_profile = "raw";
    spec.seed = static_cast<unsigned long>(seed);
    spec.duration_s = duration_s;
    return sim::simulate(spec);
}

}  // namespace

int main(int argc, char** argv) {
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 30;
    const double duration_s = argc > 2 ? std::atof(argv[2]) : 0.0;  // 0: the scenario's own
    std::vector<ZScores> acc = {{"accelerometer bias x"},         {"accelerometer bias y"},
                                {"accelerometer bias z"},         {"accelerometer scale x"},
                                {"accelerometer scale y"},        {"accelerometer scale z"},
                                {"accelerometer misalignment 1"}, {"accelerometer misalignment 2"},
                                {"accelerometer misalignment 3"}};
    std::vector<ZScores> mag = {
        {"magnetometer alignment x"}, {"magnetometer alignment y"}, {"magnetometer alignment z"}};
    // The alignment fit alone: the true hard and soft iron and accelerometer given, so that its
    // own sigma is judged apart from the errors of the fits it takes as exact.
    std::vector<ZScores> mag_given_truth = {{"magnetometer alignment x, given the truth"},
                                            {"magnetometer alignment y, given the truth"},
                                            {"magnetometer alignment z, given the truth"}};
    int nine = 0, aligned = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
        const sim::SimulatedSession poses = simulate("six-pose", seed, duration_s);
        calib::CalibrationRequest accel;
        accel.accelerometer = true;
        const calib::CalibrationRun first = calib::runCalibration(poses.session.samples, accel);
        const calib::CalibrationProfile truth = io::truthProfile({}, poses.sensor, poses.session);
        const calib::AccelerometerCalibration& c = *first.profile.accelerometer;
        const calib::AccelerometerCalibration& t = *truth.accelerometer;
        const bool misalignment = first.accelerometer->quality.parameters == 9;
        nine += misalignment;
        for (int a = 0; a < 3; ++a) {
            add(acc[a], c.bias_mps2(a), t.bias_mps2(a), c.bias_sigma_mps2(a));
            add(acc[3 + a], c.scale(a), t.scale(a), c.scale_sigma(a));
            if (misalignment)
                add(acc[6 + a], c.misalignment_rad(a), t.misalignment_rad(a),
                    c.misalignment_sigma_rad(a));
        }
        const sim::SimulatedSession tumble = simulate("tumble", seed, 0.0);
        calib::CalibrationRequest magnetometer;
        magnetometer.magnetometer = true;
        const calib::CalibrationRun second =
            calib::runCalibration(tumble.session.samples, magnetometer, first.profile);
        const calib::CalibrationProfile tumble_truth =
            io::truthProfile({}, tumble.sensor, tumble.session);
        const calib::MagnetometerCalibration& mt = *tumble_truth.magnetometer;
        const calib::MagnetometerAlignmentFit alone = calib::fitMagnetometerAlignment(
            tumble.session.samples, mt, *tumble_truth.accelerometer);
        for (int a = 0; a < 3; ++a)
            add(mag_given_truth[a], alone.alignment_rad(a), mt.alignment_rad(a),
                alone.alignment_sigma_rad(a));
        if (!second.magnetometer_alignment) continue;
        ++aligned;
        const calib::MagnetometerCalibration& m = *second.profile.magnetometer;
        for (int a = 0; a < 3; ++a)
            add(mag[a], m.alignment_rad(a), mt.alignment_rad(a), m.alignment_sigma_rad(a));
    }
    std::printf(
        "%d seeds: the accelerometer with nine parameters in %d, the magnetometer "
        "aligned in %d\n\n",
        seeds, nine, aligned);
    printTable(acc);
    printTable(mag);
    printTable(mag_given_truth);

    return 0;
}
