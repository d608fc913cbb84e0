// SPDX-License-Identifier: GPL-3.0-or-later
// How the robust filter's defaults are chosen, and how well that choice generalises
// (docs/estimator.md): leave-one-trial-out cross-validation over all development data
// (development_data.h).
//
//   robust_cross_validation evaluate [--filter NAME] [--set NAME=VALUE,...]
//       every trial's RMSE and the group means for one parameter set
//   robust_cross_validation cv [--evaluations N] [--tune NAME:LOW:HIGH,...] [--threads T]
//       for each trial: tune on all the others, score the trial it never saw; then tune on
//       everything (the defaults) and score in-sample. Prints both, side by side.
//   robust_cross_validation trace --trial NAME [--set ...] [--every SECONDS]
//       one trial's error and the filter's own uncertainty over time (mag_ms: the estimate of
//       the magnetometer's delay)
//
// The search: a (1+1) evolution strategy with the 1/5 success rule over the logarithms of the
// tuned parameters (every one is a positive physical quantity), started from the current
// defaults, a fixed seed per fold so that a run repeats exactly.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "development_data.h"
#include "imuwb/ekf_parameters.h"
#include "imuwb/filter_factory.h"
#include "imuwb/orientation_error.h"

using namespace imuwb;
using namespace imuwb::bench;

namespace {

struct Tuned {
    std::string name;
    double low, high;  // the search stays inside; each is a physical bound, not a fitted one
};

// The parameters the search may move (each with a physical meaning, attitude_ekf.h) and the
// ranges a user could have guessed for them.
const std::vector<Tuned> kDefaultTuned = {
    {"gyro_noise_density", 0.0005, 0.03},
    {"gyro_rate_noise", 0.0005, 0.05},
    {"bias_sigma_x", 1e-5, 0.005},
    {"initial_bias_sigma", 0.001, 0.1},
    {"acc_noise", 0.2, 10.0},
    {"acc_inertial_lowpass", 0.3, 10.0},
    {"heading_noise", 0.05, 10.0},
    {"sustained_window", 0.5, 20.0},
    {"gravity_direction_accuracy", 0.005, 0.2},
    {"mag_dip_tolerance", 0.01, 0.35},
    {"mag_norm_tolerance", 0.05, 1.0},
    {"mag_min_undisturbed", 0.01, 3.0},
    {"rest_gyro_threshold", 0.005, 0.1},
    {"rest_acc_threshold", 0.1, 3.0},
};

std::vector<Tuned> parseTuned(const std::string& spec) {
    std::vector<Tuned> out;
    std::stringstream ss(spec);
    for (std::string item; std::getline(ss, item, ',');) {
        Tuned t;
        const auto a = item.find(':'), b = item.rfind(':');
        if (a == std::string::npos || a == b)
            throw std::invalid_argument("--tune takes NAME:LOW:HIGH, got '" + item + "'");
        t.name = item.substr(0, a);
        t.low = std::stod(item.substr(a + 1, b - a - 1));
        t.high = std::stod(item.substr(b + 1));
        if (!(t.low > 0.0 && t.high > t.low))
            throw std::invalid_argument("--tune " + t.name + ": need 0 < LOW < HIGH");
        out.push_back(t);
    }
    return out;
}

const EkfParameter& parameter(const std::string& name) {
    for (const EkfParameter& p : ekfParameters())
        if (name == p.name) return p;
    throw std::invalid_argument("unknown EKF parameter '" + name + "'");
}

// bias_sigma_x stands for all three axes (one drift for the board, not three fitted numbers).
void setTuned(AttitudeEkfConfig& c, const std::string& name, double v) {
    if (name == "bias_sigma_x") {
        c.bias_sigma_radps.setConstant(v);
        return;
    }
    if (name == "bias_beta_x") {
        c.bias_beta_per_s.setConstant(v);
        return;
    }
    parameter(name).set(c, v);
}

AttitudeEkfConfig withValues(AttitudeEkfConfig c, const std::vector<Tuned>& tuned,
                             const std::vector<double>& log_values) {
    for (std::size_t i = 0; i < tuned.size(); ++i)
        setTuned(c, tuned[i].name, std::exp(log_values[i]));
    return c;
}

// Scores of every trial for one configuration, the trials shared out over `threads`.
std::vector<TrialScore> scoreAll(const AttitudeEkfConfig& c,
                                 const std::vector<DevelopmentTrial>& trials,
                                 const std::vector<std::size_t>& which, int threads) {
    std::vector<TrialScore> scores(trials.size());
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t k; (k = next++) < which.size();)
            scores[which[k]] = scoreTrial(c, trials[which[k]]);
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    return scores;
}

double meanLoss(const std::vector<TrialScore>& scores, const std::vector<DevelopmentTrial>& trials,
                const std::vector<std::size_t>& which) {
    double sum = 0.0;
    for (const std::size_t i : which) sum += trialLoss(scores[i], trials[i]);
    return sum / static_cast<double>(which.size());
}

struct SearchResult {
    std::vector<double> log_values;
    double loss = 0.0;
};

SearchResult search(const AttitudeEkfConfig& start, const std::vector<Tuned>& tuned,
                    const std::vector<DevelopmentTrial>& trials,
                    const std::vector<std::size_t>& train, int evaluations, unsigned seed,
                    int threads) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    SearchResult best;
    for (const Tuned& t : tuned) {
        AttitudeEkfConfig probe = start;
        double v = 0.0;
        if (t.name == "bias_sigma_x")
            v = start.bias_sigma_radps.x();
        else if (t.name == "bias_beta_x")
            v = start.bias_beta_per_s.x();
        else
            v = parameter(t.name).get(probe);
        best.log_values.push_back(std::log(std::clamp(v, t.low, t.high)));
    }
    best.loss = meanLoss(
        scoreAll(withValues(start, tuned, best.log_values), trials, train, threads), trials, train);
    double step = 0.3;  // in log units: about 35 %
    for (int e = 1; e < evaluations; ++e) {
        std::vector<double> x = best.log_values;
        for (std::size_t i = 0; i < x.size(); ++i)
            x[i] = std::clamp(x[i] + step * normal(rng), std::log(tuned[i].low),
                              std::log(tuned[i].high));
        const double loss =
            meanLoss(scoreAll(withValues(start, tuned, x), trials, train, threads), trials, train);
        if (loss < best.loss) {
            best = {x, loss};
            step *= 1.5;
        } else {
            step *= std::pow(1.5, -0.25);  // 1/5 success rule
        }
        step = std::clamp(step, 0.01, 1.0);
    }
    return best;
}

std::string describe(const std::vector<Tuned>& tuned, const std::vector<double>& log_values) {
    std::string s;
    char buf[96];
    for (std::size_t i = 0; i < tuned.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s%s=%.3g", s.empty() ? "" : " ", tuned[i].name.c_str(),
                      std::exp(log_values[i]));
        s += buf;
    }
    return s;
}

struct GroupMeans {
    std::map<std::string, std::vector<TrialScore>> by_group;
    void add(const std::string& group, const TrialScore& s) { by_group[group].push_back(s); }
    void print(const char* label) const {
        for (const auto& [group, scores] : by_group) {
            double t = 0.0, i = 0.0, p = 0.0;
            for (const TrialScore& s : scores) {
                t += s.total_deg;
                i += s.inclination_deg;
                p += s.inclination_p99_deg;
            }
            const double n = static_cast<double>(scores.size());
            std::printf(
                "%-12s %-10s %2zu trials: mean total %.3f  inclination %.3f  incl. p99 %.3f\n",
                label, group.c_str(), scores.size(), t / n, i / n, p / n);
        }
    }
};

void printTrial(const DevelopmentTrial& t, const TrialScore& s, const char* note = "") {
    std::printf("  %-46s total %7.3f  incl %6.3f  p99 %6.3f %s\n", t.name.c_str(), s.total_deg,
                s.inclination_deg, s.inclination_p99_deg, note);
}

AttitudeEkfConfig configFromArgs(const std::map<std::string, std::string>& opts) {
    const auto f = opts.find("filter");
    AttitudeEkfConfig c = defaultEkfConfig(f == opts.end() ? "robust" : f->second);
    if (const auto s = opts.find("set"); s != opts.end()) {
        std::stringstream ss(s->second);
        for (std::string item; std::getline(ss, item, ',');) setEkfParameter(c, item);
    }
    return c;
}

int runEvaluate(const std::vector<DevelopmentTrial>& trials,
                const std::map<std::string, std::string>& opts, int threads) {
    const AttitudeEkfConfig c = configFromArgs(opts);
    std::vector<std::size_t> all(trials.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    const std::vector<TrialScore> scores = scoreAll(c, trials, all, threads);
    GroupMeans means;
    for (const std::size_t i : all) {
        printTrial(trials[i], scores[i]);
        means.add(trials[i].group, scores[i]);
    }
    means.print(c.name.c_str());
    std::printf("mean loss %.4f\n", meanLoss(scores, trials, all));
    return 0;
}

// One trial's run, every `every` seconds: the inclination error, the filter's own tilt and
// bias sigma, and how it weighed the accelerometer since the last line.
int runTrace(const std::vector<DevelopmentTrial>& trials,
             const std::map<std::string, std::string>& opts) {
    const AttitudeEkfConfig c = configFromArgs(opts);
    const std::string name = opts.count("trial") ? opts.at("trial") : "";
    const double every = opts.count("every") ? std::stod(opts.at("every")) : 1.0;
    for (const DevelopmentTrial& t : trials) {
        if (t.name != name) continue;
        AttitudeEkf f(c);
        const std::vector<Quat>& ref = scoringReference(t.session, t.options.reference);
        double next = 0.0, sum2 = 0.0, max_innovation = 0.0, max_inflation = 0.0;
        std::size_t n = 0, doubted = 0, mag_disturbed = 0;
        std::printf("%7s %6s %6s %7s %7s %7s %9s %6s %7s %6s %9s %s\n", "t_s", "incl", "rms",
                    "tilt_sd", "bias_sd", "innov", "inflation", "doubt", "heading", "magdis",
                    "mag_ms", "bias [deg/s]");
        for (std::size_t i = 0; i < t.session.samples.size(); ++i) {
            f.update(t.session.samples[i]);
            if (!f.initialised() || isMissing(ref[i])) continue;
            const double incl = orientationError(f.attitude(), ref[i]).inclination_rad;
            sum2 += incl * incl;
            ++n;
            const AttitudeEkfState& st = f.state();
            max_innovation = std::max(max_innovation, st.acc_weight.last_innovation_rad);
            max_inflation = std::max(max_inflation, st.acc_weight.noise_inflation);
            doubted += st.acc_weight.doubted;
            mag_disturbed += f.magDisturbed();
            if (t.session.samples[i].t_s < next) continue;
            next += every;
            // Earth-frame angle covariance: the error state's rotation is the body frame's
            // (attitude_ekf_state.h), C(q) P_theta C(q)^T in the earth frame.
            const Eigen::Matrix3d c = f.attitude().toRotationMatrix();
            const Eigen::Matrix3d angle = c * st.p.topLeftCorner<3, 3>() * c.transpose();
            constexpr double deg = 180.0 / 3.14159265358979323846;
            const double heading = orientationError(f.attitude(), ref[i]).heading_rad;
            std::printf(
                "%7.1f %6.2f %6.2f %7.2f %7.3f %7.2f %9.1f %6zu %7.2f %6zu %9.2f %6.2f %6.2f "
                "%6.2f\n",
                t.session.samples[i].t_s, incl * deg, std::sqrt(sum2 / n) * deg,
                std::sqrt(angle(0, 0) + angle(1, 1)) * deg,
                std::sqrt(st.p(kBiasErrorRow, kBiasErrorRow)) * deg, max_innovation * deg,
                max_inflation, doubted, heading * deg, mag_disturbed, 1e3 * st.mag_delay.estimate_s,
                st.x(4) * deg, st.x(5) * deg, st.x(6) * deg);
            max_innovation = max_inflation = 0.0;
            doubted = mag_disturbed = 0;
        }
        return 0;
    }
    throw std::invalid_argument("no trial named '" + name + "'");
}

int runCrossValidation(const std::vector<DevelopmentTrial>& trials,
                       const std::map<std::string, std::string>& opts, int threads) {
    const AttitudeEkfConfig start = configFromArgs(opts);
    const int evaluations = opts.count("evaluations") ? std::stoi(opts.at("evaluations")) : 150;
    const std::vector<Tuned> tuned =
        opts.count("tune") ? parseTuned(opts.at("tune")) : kDefaultTuned;
    const std::size_t n = trials.size();
    std::vector<TrialScore> held_out(n);
    std::vector<std::string> fold_parameters(n);
    std::atomic<std::size_t> next{0};
    std::mutex print;
    // Folds in parallel, each scoring its trials on one thread.
    auto work = [&] {
        for (std::size_t k; (k = next++) < n;) {
            std::vector<std::size_t> train;
            for (std::size_t i = 0; i < n; ++i)
                if (i != k) train.push_back(i);
            const SearchResult r = search(start, tuned, trials, train, evaluations,
                                          1000 + static_cast<unsigned>(k), 1);
            held_out[k] = scoreTrial(withValues(start, tuned, r.log_values), trials[k]);
            fold_parameters[k] = describe(tuned, r.log_values);
            const std::lock_guard<std::mutex> lock(print);
            std::printf("fold %2zu held out %-44s incl %6.3f total %7.3f   %s\n", k,
                        trials[k].name.c_str(), held_out[k].inclination_deg, held_out[k].total_deg,
                        fold_parameters[k].c_str());
            std::fflush(stdout);
        }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();

    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    const SearchResult in_sample = search(start, tuned, trials, all, evaluations, 999, threads);
    const AttitudeEkfConfig fitted = withValues(start, tuned, in_sample.log_values);
    const std::vector<TrialScore> fitted_scores = scoreAll(fitted, trials, all, threads);
    const std::vector<TrialScore> start_scores = scoreAll(start, trials, all, threads);
    GroupMeans cv, in, before;
    std::printf("\n%-46s   %-22s %-22s %-22s\n", "trial", "cross-validated", "in-sample",
                "start (defaults)");
    for (std::size_t i = 0; i < n; ++i) {
        std::printf("  %-46s %6.3f / %-14.3f %6.3f / %-14.3f %6.3f / %.3f\n",
                    trials[i].name.c_str(), held_out[i].inclination_deg, held_out[i].total_deg,
                    fitted_scores[i].inclination_deg, fitted_scores[i].total_deg,
                    start_scores[i].inclination_deg, start_scores[i].total_deg);
        cv.add(trials[i].group, held_out[i]);
        in.add(trials[i].group, fitted_scores[i]);
        before.add(trials[i].group, start_scores[i]);
    }
    std::printf("(inclination / total RMSE in deg)\n");
    cv.print("cross-val.");
    in.print("in-sample");
    before.print("start");
    std::printf("loss: cross-validated %.4f, in-sample %.4f, start %.4f\n",
                meanLoss(held_out, trials, all), meanLoss(fitted_scores, trials, all),
                meanLoss(start_scores, trials, all));
    std::printf("fitted on all trials: %s\n", describe(tuned, in_sample.log_values).c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc < 2) throw std::invalid_argument("usage: robust_cross_validation evaluate|cv ...");
        const std::string mode = argv[1];
        std::map<std::string, std::string> opts;
        for (int i = 2; i < argc; ++i) {
            const std::string a = argv[i];
            if (a.rfind("--", 0) != 0 || i + 1 >= argc)
                throw std::invalid_argument("options are --name value, got '" + a + "'");
            opts[a.substr(2)] = argv[++i];
        }
        const int threads = opts.count("threads") ? std::stoi(opts.at("threads")) : 2;
        const std::vector<DevelopmentTrial> trials = loadDevelopmentTrials(
            opts.count("shared") ? opts.at("shared") : std::string(IMUWB_SHARED_DIR));
        if (mode == "evaluate") return runEvaluate(trials, opts, threads);
        if (mode == "cv") return runCrossValidation(trials, opts, threads);
        if (mode == "trace") return runTrace(trials, opts);
        throw std::invalid_argument("unknown mode '" + mode + "' (evaluate, cv)");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "robust_cross_validation: %s\n", e.what());
        return 1;
    }
}
