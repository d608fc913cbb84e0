// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/reference_device.h"

#include <QtConcurrent/QtConcurrentRun>
#include <cmath>

namespace imuwb::device {

namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;

// Keeps the samples of the last `span_s` (and their references) in a sliding window.
void trim(Session& s, double span_s) {
    if (s.samples.empty()) return;
    const double from = s.samples.back().t_s - span_s;
    std::size_t n = 0;
    while (n < s.samples.size() && s.samples[n].t_s < from) ++n;
    if (n < 512 && n < s.samples.size() / 8) return;  // trimmed in blocks, not per sample
    s.samples.erase(s.samples.begin(), s.samples.begin() + static_cast<std::ptrdiff_t>(n));
    s.reference.erase(s.reference.begin(), s.reference.begin() + static_cast<std::ptrdiff_t>(n));
}

QString describe(const io::StoredAlignment& a) {
    const EulerZyx e = eulerFromQuat(a.reference_to_board);
    const QString drift = a.clock_drift_sigma > 0.0
                              ? QString("drift %1 ppm").arg(1e6 * a.clock_drift, 0, 'f', 0)
                              : QString("drift not yet (one window)");
    return QString(
               "clock %1 ms (σ %2), %3\nmounting roll %4° pitch %5° yaw %6° (σ %7°)\n"
               "heading %8° (σ %9°)")
        .arg(1e3 * a.clock_offset_s, 0, 'f', 2)
        .arg(1e3 * a.clock_offset_sigma_s, 0, 'f', 2)
        .arg(drift)
        .arg(e.roll_rad * kDeg, 0, 'f', 2)
        .arg(e.pitch_rad * kDeg, 0, 'f', 2)
        .arg(e.yaw_rad * kDeg, 0, 'f', 2)
        .arg(a.mounting_sigma_rad.maxCoeff() * kDeg, 0, 'f', 3)
        .arg(a.heading_offset_rad * kDeg, 0, 'f', 2)
        .arg(a.heading_offset_sigma_rad * kDeg, 0, 'f', 2);
}
}  // namespace

ReferenceDevice::ReferenceDevice(QObject* parent) : QObject(parent) {
    realign_.setInterval(2000);
    connect(&realign_, &QTimer::timeout, this, &ReferenceDevice::realign);
    connect(&worker_, &QFutureWatcher<io::StoredAlignment>::finished, this,
            &ReferenceDevice::alignmentDone);
    alignment_text_ = "no reference device";
}

ReferenceDevice::~ReferenceDevice() {
    // Whoever listens may be half destroyed by now (a window closing): no more signals.
    blockSignals(true);
    close();
    worker_.waitForFinished();
}

void ReferenceDevice::open(const SerialSettings& settings, const std::string& protocol) {
    auto pipeline = std::make_unique<LinkPipeline>(protocol, protocol::DecoderOptions{});
    close();
    pipeline_ = std::move(pipeline);
    port_ = settings.port;
    board_window_ = {};
    reference_window_ = {};
    track_ = {};
    alignment_.reset();
    alignment_text_ = "not aligned yet: waiting for " + QString::number(kMinAlignSpan_s) +
                      " s of both streams with motion";
    emit alignmentChanged(alignment_text_);
    link_ = std::make_unique<SerialLinkThread>(settings);
    connect(link_->link(), &SerialLink::bytesReceived, this, &ReferenceDevice::bytes);
    connect(link_->link(), &SerialLink::stateChanged, this, [this](bool up, const QString& why) {
        if (pipeline_) pipeline_->linkState(up, LinkPipeline::nowNs());
        emit connectionChanged(up, why);
    });
    link_->start();
    realign_.start();
}

void ReferenceDevice::close() {
    if (!link_) return;
    realign_.stop();
    link_.reset();
    release(true);
    alignment_text_ = "no reference device";
    emit alignmentChanged(alignment_text_);
    emit connectionChanged(false, "closed");
}

LinkStatistics ReferenceDevice::statistics() const {
    return pipeline_ ? pipeline_->statistics() : LinkStatistics{};
}

void ReferenceDevice::bytes(const QByteArray& b, qint64 host_ns) {
    if (!pipeline_) return;
    decoded_.clear();
    pipeline_->feed(host_ns,
                    std::span(reinterpret_cast<const std::uint8_t*>(b.data()),
                              static_cast<std::size_t>(b.size())),
                    decoded_);
    const double host_s = static_cast<double>(host_ns) * 1e-9;
    for (const StampedSample& s : decoded_) {
        reference_lag_s_ = std::min(reference_lag_s_.value_or(1e300), host_s - s.sample.t_s);
        reference_window_.samples.push_back(s.sample);
        reference_window_.reference.push_back(s.reference ? *s.reference : missingAttitude());
        if (s.reference) track_.add(s.sample.t_s, *s.reference);
    }
    trim(reference_window_, kAlignWindow_s);
    if (const auto latest = track_.latest()) track_.dropBefore(*latest - kAlignWindow_s);
    release(false);
}

void ReferenceDevice::boardBatch(const LiveBatch& b) {
    if (!link_) {
        emit joined(b);
        return;
    }
    if (b.size() > 0) {
        const double host_s = static_cast<double>(LinkPipeline::nowNs()) * 1e-9;
        board_lag_s_ = std::min(board_lag_s_.value_or(1e300), host_s - b.samples.back().t_s);
    }
    for (std::size_t i = 0; i < b.size(); ++i) {
        board_window_.samples.push_back(b.samples[i]);
        board_window_.reference.push_back(b.estimates[i]);  // the main filter's, for the heading
    }
    trim(board_window_, kAlignWindow_s);
    pending_.append(b, 0, b.size());
    release(false);
}

void ReferenceDevice::release(bool everything) {
    if (pending_.size() == 0) return;
    const double newest = pending_.samples.back().t_s;
    const std::optional<double> reference_latest = track_.latest();
    std::size_t n = 0;
    for (; n < pending_.size(); ++n) {
        const double t = pending_.samples[n].t_s;
        // The reference is this device's: one the board's own stream carried (a simulator's
        // truth, an autopilot's estimate) is not shown under its name, before the alignment
        // or after.
        pending_.references[n].reset();
        if (alignment_ && reference_latest) {
            if (alignment_->referenceTime(t) <= *reference_latest) {
                const Quat q = io::alignedReferenceAt(track_, *alignment_, t);
                if (!isMissing(q)) pending_.references[n] = q;
                continue;
            }
        }
        // Not covered (yet): held while it is recent, unless the whole lot goes out.
        if (!everything && alignment_ && newest - t < kMaxHold_s) break;
    }
    if (n == 0) return;
    LiveBatch out;
    out.append(pending_, 0, n);
    // What the filters have learned by the newest board sample, which is a little ahead of the
    // samples released: the views would otherwise never see it while samples are held.
    out.learned = pending_.learned;
    LiveBatch rest;
    rest.append(pending_, n, pending_.size());
    pending_ = std::move(rest);
    emit joined(out);
}

void ReferenceDevice::realign() {
    if (worker_.isRunning() || board_window_.samples.size() < 2 ||
        reference_window_.samples.size() < 2)
        return;
    const double board_span = board_window_.samples.back().t_s - board_window_.samples.front().t_s;
    const double reference_span =
        reference_window_.samples.back().t_s - reference_window_.samples.front().t_s;
    if (std::min(board_span, reference_span) < kMinAlignSpan_s || !board_lag_s_ ||
        !reference_lag_s_)
        return;
    // t_reference ~ t_board + (board lag - reference lag): the reference's times are moved by
    // that for the fit and the offset is given back after it.
    coarse_offset_s_ = *board_lag_s_ - *reference_lag_s_;
    board_lag_s_.reset();
    reference_lag_s_.reset();
    Session reference = reference_window_;  // a copy: the worker must not see the window change
    for (ImuSample& x : reference.samples) x.t_s -= coarse_offset_s_;
    worker_.setFuture(QtConcurrent::run([board = board_window_, reference = std::move(reference)] {
        return io::alignDevices(board, reference, board.reference, "the main filter");
    }));
}

void ReferenceDevice::alignmentDone() {
    io::StoredAlignment a = worker_.result();
    a.clock_offset_s += coarse_offset_s_;
    if (!a.refused.empty()) {
        alignment_text_ =
            (alignment_ ? "kept the last alignment; now refused: " : "not aligned: ") +
            QString::fromStdString(a.refused);
    } else {
        alignment_ = a;
        alignment_text_ = "aligned: " + describe(a);
    }
    emit alignmentChanged(alignment_text_);
}

}  // namespace imuwb::device
