// SPDX-License-Identifier: GPL-3.0-or-later
// What a kill -9 of `record` loses (issue 14, point 8: at most 100 ms, also with both cores
// busy). The bench is the board: it opens a pty and writes one frame per millisecond (native or
// MAVLink, acc x = the frame's number k), `record` reads it, optionally two busy loops keep both
// cores busy, and 2-4 s in `record` is killed with SIGKILL. Then
//   raw loss = the frames written before the kill that NAME.raw does not decode to, and
//   csv loss = those NAME.csv does not hold, each in ms (one frame per ms).
// Usage: record_kill9 RUNS native|mavlink [loaded|idle|stopped]   (docs/protocol.md has the
// figures). `stopped` checks the bench itself: `record` is stopped (SIGSTOP) 200 ms before the
// kill, so each run must report about 200 ms.
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "imuwb/device/link_pipeline.h"
#include "imuwb/device/raw_replay.h"
#include "imuwb/device/recorder.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/protocol/encoder.h"

namespace {

std::int64_t monotonicNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

pid_t spawn(const std::vector<std::string>& argv) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        std::vector<char*> args;
        for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
        args.push_back(nullptr);
        ::execv(args[0], args.data());
        ::_exit(127);
    }
    return pid;
}

// Writes frame k at k ms after the reader opened the pty, until `stop`; returns the host time
// each frame's write returned.
std::vector<std::int64_t> writeFrames(int master, const std::string& protocol,
                                      const std::atomic<bool>& stop) {
    std::vector<std::int64_t> written_ns;
    for (int i = 0; i < 1000 && !stop; ++i) {  // POLLHUP while no one has the slave open
        pollfd p{master, POLLOUT, 0};
        if (::poll(&p, 1, 10) >= 0 && !(p.revents & POLLHUP)) break;
    }
    const auto start = std::chrono::steady_clock::now();
    for (std::uint32_t k = 0; !stop; ++k) {
        imuwb::protocol::WireSample w;
        w.sample.t_s = k * 1e-3;
        w.sample.acc_mps2 = imuwb::Vec3(static_cast<double>(k), 0.0, -9.8);
        w.sample.gyro_radps = imuwb::Vec3::Zero();
        w.sample.mag_uT = imuwb::Vec3(20.0, 0.0, 40.0);
        w.sequence = k;
        const std::vector<std::uint8_t> bytes = imuwb::protocol::encodeSample(protocol, w);
        std::this_thread::sleep_until(start + std::chrono::milliseconds(k));
        std::size_t off = 0;
        while (off < bytes.size() && !stop) {
            const ssize_t n = ::write(master, bytes.data() + off, bytes.size() - off);
            if (n > 0)
                off += static_cast<std::size_t>(n);
            else if (n < 0 && errno != EINTR && errno != EAGAIN)
                break;
        }
        written_ns.push_back(monotonicNs());
    }
    return written_ns;
}

// The highest frame number among the samples (acc x), or -1.
double lastFrame(const imuwb::Session& s) {
    double k = -1.0;
    for (const imuwb::ImuSample& x : s.samples) k = std::max(k, x.acc_mps2.x());
    return k;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: record_kill9 RUNS PROTOCOL [loaded|idle]\n");
        return 2;
    }
    const int runs = std::max(1, std::atoi(argv[1]));
    const std::string protocol = argv[2];
    const std::string mode = argc < 4 ? "loaded" : argv[3];
    const bool loaded = mode == "loaded", stopped = mode == "stopped";
    const std::string cli = IMUWB_CLI;
    std::mt19937 random(7);
    std::vector<double> raw_loss_ms, csv_loss_ms;
    for (int run = 0; run < runs; ++run) {
        int master = -1, slave = -1;
        char path[256];
        if (::openpty(&master, &slave, path, nullptr, nullptr) != 0) return 1;
        ::close(slave);  // the reader opens it
        std::atomic<bool> stop{false};
        std::vector<std::int64_t> written_ns;
        std::thread writer([&] { written_ns = writeFrames(master, protocol, stop); });
        std::vector<pid_t> spinners;
        if (loaded)
            for (int core = 0; core < 2; ++core) {
                const pid_t p = ::fork();
                if (p == 0)
                    for (volatile unsigned long i = 0;; i = i + 1) {
                    }
                spinners.push_back(p);
            }
        const std::string name = "/tmp/record_kill9_" + std::to_string(::getpid());
        const pid_t rec =
            spawn({cli, "record", "--port", path, "--protocol", protocol, "-o", name});
        std::this_thread::sleep_for(
            std::chrono::milliseconds(2000 + std::uniform_int_distribution<int>(0, 2000)(random)));
        if (stopped) {
            ::kill(rec, SIGSTOP);
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
        const std::int64_t killed_ns = monotonicNs();
        ::kill(rec, SIGKILL);
        ::waitpid(rec, nullptr, 0);
        for (const pid_t p : spinners) ::kill(p, SIGKILL);
        for (const pid_t p : spinners) ::waitpid(p, nullptr, 0);
        stop = true;
        writer.join();
        ::close(master);
        // The frames whose write returned before the kill.
        const double sent = static_cast<double>(
            std::lower_bound(written_ns.begin(), written_ns.end(), killed_ns) - written_ns.begin());
        try {
            const imuwb::device::RawRecording raw = imuwb::device::readRawRecording(name + ".raw");
            imuwb::device::LinkPipeline pipeline(protocol, imuwb::protocol::DecoderOptions{},
                                                 false);
            const imuwb::Session decoded = imuwb::device::decodeRawRecording(raw, pipeline);
            const imuwb::Session csv = imuwb::io::readSessionCsv(name + ".csv");
            const double raw_ms = std::max(0.0, sent - 1.0 - lastFrame(decoded));
            const double csv_ms = std::max(0.0, sent - 1.0 - lastFrame(csv));
            raw_loss_ms.push_back(raw_ms);
            csv_loss_ms.push_back(csv_ms);
            std::printf("run %2d: raw %.0f ms, csv %.0f ms (%zu samples kept)\n", run + 1, raw_ms,
                        csv_ms, csv.samples.size());
        } catch (const std::exception& e) {
            std::printf("run %2d: unreadable: %s\n", run + 1, e.what());
        }
        std::remove((name + ".raw").c_str());
        std::remove((name + ".csv").c_str());
    }
    std::printf(
        "%s, %s, %d runs: raw loss median %.1f ms, max %.1f ms; csv loss median %.1f ms, "
        "max %.1f ms\n",
        protocol.c_str(), loaded ? "both cores busy" : mode.c_str(), runs, median(raw_loss_ms),
        raw_loss_ms.empty() ? 0.0 : *std::max_element(raw_loss_ms.begin(), raw_loss_ms.end()),
        median(csv_loss_ms),
        csv_loss_ms.empty() ? 0.0 : *std::max_element(csv_loss_ms.begin(), csv_loss_ms.end()));
    return 0;
}
