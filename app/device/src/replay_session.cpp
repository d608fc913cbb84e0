// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/replay_session.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "imuwb/device/raw_replay.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::device {

namespace {
Session loadAny(const std::string& path) {
    if (std::filesystem::path(path).extension() == ".raw") {
        LinkPipeline pipeline("auto", {}, false);
        Session s = decodeRawRecording(readRawRecording(path), pipeline);
        if (s.samples.empty())
            throw std::runtime_error(path + ": no samples decoded (protocol " +
                                     pipeline.statistics().protocol + ")");
        return s;
    }
    return io::loadSession(path);
}
}  // namespace

ReplaySession::ReplaySession(QObject* parent) : QObject(parent) {
    timer_.setTimerType(Qt::PreciseTimer);
    timer_.setInterval(20);
    connect(&timer_, &QTimer::timeout, this, &ReplaySession::tick);
}

void ReplaySession::open(const QString& path) {
    Session loaded = loadAny(path.toStdString());
    if (loaded.samples.empty()) throw std::runtime_error(path.toStdString() + ": no samples");
    pause();
    session_ = std::move(loaded);
    path_ = path;
    const std::vector<Quat>* ref = !session_.truth.empty()       ? &session_.truth
                                   : !session_.reference.empty() ? &session_.reference
                                                                 : nullptr;
    reference_kind_ = ref == &session_.truth ? "truth" : ref ? "reference" : "";
    reference_.assign(session_.samples.size(), std::nullopt);
    if (ref)
        for (std::size_t i = 0; i < ref->size(); ++i)
            if (!isMissing((*ref)[i])) reference_[i] = (*ref)[i];
    position_s_ = startSeconds();
    refilter();
}

void ReplaySession::close() {
    pause();
    session_ = Session{};
    reference_.clear();
    path_.clear();
    processed_ = 0;
    emit restarted();
}

double ReplaySession::startSeconds() const {
    return session_.samples.empty() ? 0.0 : session_.samples.front().t_s;
}

double ReplaySession::endSeconds() const {
    return session_.samples.empty() ? 0.0 : session_.samples.back().t_s;
}

std::size_t ReplaySession::indexAfter(double t_s) const {
    const auto it = std::upper_bound(session_.samples.begin(), session_.samples.end(), t_s,
                                     [](double t, const ImuSample& s) { return t < s.t_s; });
    return static_cast<std::size_t>(it - session_.samples.begin());
}

void ReplaySession::refilter() {
    filters_.reset();
    processed_ = 0;
    emit restarted();
    advanceTo(indexAfter(position_s_), true);
}

void ReplaySession::seek(double t_s) {
    if (!isOpen()) return;
    position_s_ = std::clamp(t_s, startSeconds(), endSeconds());
    // The views get the context before the playhead; what of it was played already is not
    // kept, so then the filters run again from the start.
    if (indexAfter(position_s_ - kContextSeconds) < processed_) {
        refilter();
    } else {
        emit restarted();
        advanceTo(indexAfter(position_s_), true);
    }
    emit positionChanged(position_s_);
}

void ReplaySession::setSpeed(double factor) { speed_ = std::clamp(factor, 0.1, 100.0); }

void ReplaySession::play() {
    if (!isOpen() || playing()) return;
    if (position_s_ >= endSeconds()) seek(startSeconds());
    wall_.start();
    timer_.start();
    emit playingChanged(true);
}

void ReplaySession::pause() {
    if (!playing()) return;
    timer_.stop();
    emit playingChanged(false);
}

void ReplaySession::tick() {
    position_s_ = std::min(endSeconds(), position_s_ + speed_ * wall_.nsecsElapsed() * 1e-9);
    wall_.restart();
    advanceTo(indexAfter(position_s_), false);
    emit positionChanged(position_s_);
    if (position_s_ >= endSeconds()) pause();
}

void ReplaySession::advanceTo(std::size_t end, bool context_only) {
    if (end <= processed_) return;
    const double keep_from = context_only ? session_.samples[end - 1].t_s - kContextSeconds
                                          : -std::numeric_limits<double>::infinity();
    LiveBatch out, scratch;
    for (; processed_ < end; ++processed_) {
        const std::size_t i = processed_;
        if (session_.samples[i].t_s < keep_from) {
            // Run, so the filters' state is right, but not shown.
            scratch.clear();
            filters_.process(session_.samples[i], reference_[i], scratch);
            continue;
        }
        filters_.process(session_.samples[i], reference_[i], out);
    }
    if (out.size() == 0) return;
    emit batch(out);
    if (!context_only) emit played(out);
}

}  // namespace imuwb::device
