// SPDX-License-Identifier: GPL-3.0-or-later
// A bench for test_board_registry: writes N profiles to a registry, each of the given boards in
// turn, as a second process would on a second bench. Usage: registry_writer LOCATION PROFILE.json
// BENCH N BOARD...
#include <QCoreApplication>
#include <cstdio>
#include <string>

#include "imuwb/io/atomic_file.h"
#include "imuwb/registry/board_registry.h"

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    if (argc < 6) {
        std::fprintf(stderr, "usage: registry_writer LOCATION PROFILE.json BENCH N BOARD...\n");
        return 2;
    }
    try {
        imuwb::registry::BoardRegistry reg(imuwb::registry::RegistryLocation::parse(argv[1]));
        const std::string profile = imuwb::io::readWholeFile(argv[2]);
        const int n = std::stoi(argv[4]);
        for (int k = 0; k < n; ++k) reg.add(argv[5 + k % (argc - 5)], profile, argv[3]);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "registry_writer: %s\n", e.what());
        return 1;
    }
    return 0;
}
