// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The CLI as a user runs it: a separate process (IMUWB_CLI, set by tests/CMakeLists.txt), its
// exit code and its output.

#include <QProcess>
#include <QString>
#include <QStringList>

namespace imuwb::test_support {

struct Run {
    int code = -1;
    QString out, err;
};

inline Run cli(const QStringList& args, int timeout_ms = 120000) {
    QProcess p;
    p.start(IMUWB_CLI, args);
    if (!p.waitForFinished(timeout_ms)) {
        p.kill();
        p.waitForFinished();
        return {-2, QString::fromUtf8(p.readAllStandardOutput()),
                "timed out: " + QString::fromUtf8(p.readAllStandardError())};
    }
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1,
            QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

}  // namespace imuwb::test_support
