// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// x-IMU3 (x-io Technologies) data and command messages (x-IMU3 user manual, "Communication
// protocol" and "Technical specification"; ../shared/notes/serial-formats.md). Every message
// ends with LF, which appears nowhere else in it.
//  ASCII:  "I,<timestamp us>,gx,gy,gz [deg/s],ax,ay,az [g]"   -> a sample
//          "M,<us>,mx,my,mz [a.u.]"                            -> the next sample's field
//          "Q,<us>,w,x,y,z"; "L" and "E" start with the same quaternion -> a reference attitude
//          "T,<us>,temperature [deg C]"                        -> the next samples' temperature
//          "N,<us>,text", "F,<us>,text" (notification, error)  -> a message
//  Binary: the ASCII id + 0x80 (0xC9 I, 0xCD M, 0xD1 Q, ...), the timestamp as a little-endian
//          u64, the arguments as little-endian float32, LF; LF and 0xDB inside are stuffed as
//          DB DC and DB DD (SLIP with END = 0x0A). A message is ASCII or binary by its first
//          byte, so a stream may mix them.
//  Commands: a JSON object, {"key":value}, counted; a ping response's "sn" or a reply's
//          "serial_number" gives the board's identity ("ximu3:" + the serial number) and is
//          passed on as a message.
// Other data messages (rotation matrix, Euler angles, high-g, battery, RSSI, ...) are counted
// and skipped. There is no checksum: samples are checked as a text format's are
// (flagImplausible), and samples lost are counted by the board's clock.
//
// Units: 1 g = kStandardGravity_mps2; the calibrated magnetometer's 1 a.u. is the field's
// magnitude at its calibration (kNormalisedFieldUT). Axes: the x-IMU3's own (its Z reads +1 g
// lying flat), taken as the body axes (decoder.h). The quaternion rotates those axes to the
// earth frame the device's "AHRS axes convention" setting chose, which is not on the wire
// (DecoderOptions::ximu3_earth, NWU by default as the device's is); it is turned to NED.
//
// The AHRS runs on every inertial sample and stamps its output with that sample's timestamp.
// A quaternion is the reference of the inertial sample at the same instant: the same timestamp,
// or, when the message rates differ, the sample nearer than half a sample step, before or after
// it (the decoder holds the last sample until the next inertial message, and a quaternion ahead
// of it until that message, or finish()). One farther from every sample is a reference attitude
// of its own.

#include <optional>

#include "imuwb/protocol/decoder.h"

namespace imuwb::protocol {

// The earth frames an x-IMU3's quaternion can be in ("nwu", "enu", "ned"); an empty name is
// "nwu". nullopt for any other name.
enum class Ximu3Earth { Nwu, Enu, Ned };
std::optional<Ximu3Earth> ximu3EarthFromName(const std::string& name);

class Ximu3Decoder final : public Decoder {
  public:
    // Throws std::invalid_argument for an earth frame that is not one of ximu3EarthFromName's.
    explicit Ximu3Decoder(const std::string& earth = {});
    std::string name() const override { return "ximu3"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;
    void finish(DecodedBatch& out) override;
    std::size_t pending() const override { return held_ ? 1 : 0; }
    std::string describe() const override;

  private:
    // The longest message kept [bytes]: the device's own decoder's buffer; a longer run without
    // LF is garbage.
    static constexpr std::size_t kMaxMessage = 4096;
    void message(std::vector<std::uint8_t>& bytes, DecodedBatch& out);
    void dataMessage(char id, std::uint64_t timestamp_us, const double* args, std::size_t count,
                     DecodedBatch& out);
    void malformed(char id);  // counts a malformed message of type id
    void textMessage(const std::string& kind, const std::string& text, DecodedBatch& out);
    void commandMessage(const std::string& json, DecodedBatch& out);
    void release(DecodedBatch& out);

    Ximu3Earth earth_;
    std::vector<std::uint8_t> message_;
    std::vector<double> fields_;  // an ASCII message's arguments, kept to spare an allocation
    bool overflowed_ = false;
    bool sameInstant(double a_s, double b_s) const;             // within half the last sample step
    void alone(const ReferenceAttitude& r, DecodedBatch& out);  // one at no sample's instant
    std::optional<DecodedSample> held_;
    std::optional<ReferenceAttitude> pending_reference_;  // a quaternion ahead of held_
    double last_step_s_ = 0.0;                            // between the last two samples
    std::optional<Vec3> pending_field_uT_;                // the next sample's field
    Vec3 last_field_uT_ = Vec3::Zero();                   // the last field a sample carried
    double temperature_C_;
    std::uint64_t other_messages_ = 0, ascii_messages_ = 0, binary_messages_ = 0,
                  command_messages_ = 0, quaternions_ = 0;
};

}  // namespace imuwb::protocol
