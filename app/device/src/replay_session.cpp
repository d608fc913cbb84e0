// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/replay_session.h"

#include <QtConcurrent/QtConcurrentRun>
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
        LinkPipeline pipeline("auto", std::string(), false);
        Session s = decodeRawRecording(readRawRecording(path), pipeline);
        if (s.samples.empty())
            throw std::runtime_error(path + ": no samples decoded (protocol " +
                                     pipeline.statistics().protocol + ")");
        return s;
    }
    return io::loadSession(path);
}
}  // namespace

struct ReplaySession::CatchUp {
    FilterBank bank;
    LiveBatch context;
    std::size_t end = 0;
};

ReplaySession::ReplaySession(QObject* parent) : QObject(parent) {
    timer_.setTimerType(Qt::PreciseTimer);
    timer_.setInterval(20);
    connect(&timer_, &QTimer::timeout, this, &ReplaySession::tick);
}

ReplaySession::~ReplaySession() { cancelCatchUp(); }

void ReplaySession::open(const QString& path) {
    Session loaded = loadAny(path.toStdString());
    if (loaded.samples.empty()) throw std::runtime_error(path.toStdString() + ": no samples");
    pause();
    cancelCatchUp();  // the worker reads session_
    session_ = std::move(loaded);
    path_ = path;
    const std::vector<Quat>* ref = !session_.truth.empty()       ? &session_.truth
                                   : !session_.reference.empty() ? &session_.reference
                                                                 : nullptr;
    reference_description_.clear();
    if (const std::string* device = io::unalignedReferenceDevice(session_); !ref && device)
        reference_description_ = "none: the reference device " + *device;
    if (ref) {
        const bool truth = ref == &session_.truth;
        const std::string* own = session_.findMetadata(truth ? "truth" : "reference");
        reference_description_ =
            own ? *own : std::string(truth ? "true attitude" : "recorded reference");
    }
    reference_.assign(session_.samples.size(), std::nullopt);
    if (ref)
        for (std::size_t i = 0; i < ref->size(); ++i)
            if (!isMissing((*ref)[i])) reference_[i] = (*ref)[i];
    position_s_ = startSeconds();
    refilter();
}

void ReplaySession::close() {
    pause();
    cancelCatchUp();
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
    if (isOpen()) startCatchUp(indexAfter(position_s_), true);
}

void ReplaySession::seek(double t_s) {
    if (!isOpen()) return;
    position_s_ = std::clamp(t_s, startSeconds(), endSeconds());
    // The views get the context before the playhead; what of it was played already is not
    // kept, so then the filters run again from the start.
    startCatchUp(indexAfter(position_s_), indexAfter(position_s_ - kContextSeconds) < processed_);
    emit positionChanged(position_s_);
}

void ReplaySession::startCatchUp(std::size_t end, bool from_start) {
    // A cancelled catch-up from the start leaves processed_ and the bank where they were, but
    // they were meant to be thrown away: the next one starts from the start too.
    from_start = from_start || (pending_ && pending_from_start_);
    cancelCatchUp();
    auto bank = std::make_shared<FilterBank>(filters_);
    std::size_t begin = processed_;
    if (from_start) {
        bank->reset();
        begin = 0;
    }
    pending_ = true;
    pending_from_start_ = from_start;
    const std::uint64_t generation = ++generation_;
    auto cancel = std::make_shared<std::atomic<bool>>(false);
    cancel_ = cancel;
    worker_ = QtConcurrent::run([this, bank, begin, end, generation, cancel] {
        auto result = std::make_shared<CatchUp>();
        result->end = end;
        const double keep_from = end > 0 ? session_.samples[end - 1].t_s - kContextSeconds : 0.0;
        runFilters(*bank, begin, end, keep_from, result->context, cancel.get());
        if (cancel->load()) return;
        result->bank = std::move(*bank);
        // Queued to the GUI thread; dropped if this session is gone by then.
        QMetaObject::invokeMethod(
            this, [this, generation, result] { finishCatchUp(generation, result); },
            Qt::QueuedConnection);
    });
}

void ReplaySession::finishCatchUp(std::uint64_t generation, const std::shared_ptr<CatchUp>& r) {
    if (!pending_ || generation != generation_) return;  // superseded
    pending_ = false;
    filters_ = std::move(r->bank);
    processed_ = r->end;
    emit restarted();
    if (r->context.size() > 0) emit batch(r->context);
    advanceTo(indexAfter(position_s_));  // what the playhead passed meanwhile
}

void ReplaySession::cancelCatchUp() {
    if (cancel_) cancel_->store(true);
    worker_.waitForFinished();
    cancel_.reset();
    pending_ = false;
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
    if (!pending_) advanceTo(indexAfter(position_s_));
    emit positionChanged(position_s_);
    if (position_s_ >= endSeconds()) pause();
}

void ReplaySession::advanceTo(std::size_t end) {
    if (end <= processed_) return;
    LiveBatch out;
    runFilters(filters_, processed_, end, -std::numeric_limits<double>::infinity(), out, nullptr);
    processed_ = end;
    emit batch(out);
    emit played(out);
}

void ReplaySession::runFilters(FilterBank& bank, std::size_t begin, std::size_t end,
                               double keep_from_s, LiveBatch& out,
                               const std::atomic<bool>* cancel) const {
    LiveBatch scratch;
    for (std::size_t i = begin; i < end; ++i) {
        if (cancel && (i - begin) % 1024 == 0 && cancel->load(std::memory_order_relaxed)) return;
        if (session_.samples[i].t_s < keep_from_s) {
            // Run, so the filters' state is right, but not shown.
            scratch.clear();
            bank.process(session_.samples[i], reference_[i], scratch);
            continue;
        }
        bank.process(session_.samples[i], reference_[i], out);
    }
    bank.noteLearned(out);
}

}  // namespace imuwb::device
