// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/imu_sample.h"

namespace imuwb {

const std::string* Session::findMetadata(const std::string& key) const {
    for (const auto& [k, v] : metadata)
        if (k == key) return &v;
    return nullptr;
}

void Session::setMetadata(const std::string& key, const std::string& value) {
    for (auto& [k, v] : metadata)
        if (k == key) {
            v = value;
            return;
        }
    metadata.emplace_back(key, value);
}

}  // namespace imuwb
