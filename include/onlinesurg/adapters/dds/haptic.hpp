#pragma once
/// A CRTK haptic master (a dVRK MTM) on DDS, both sides, as the arm has them (device_server.hpp,
/// dds_arm.hpp):
/// - HapticServer serves any adapters::HapticInterface (the SimulatedHapticDevice, a driver):
///   publishes /<name>/measured_cp (geometry_msgs/PoseStamped, m) and /<name>/measured_cv
///   (geometry_msgs/TwistStamped, m/s) at `rate_hz`, executes /<name>/servo_cf
///   (geometry_msgs/WrenchStamped, N and N m) — the dVRK's names, "MTMR" by default;
/// - DdsHaptic is the adapters::HapticInterface of a remote master (a dVRK MTM over ROS 2 or a
///   HapticServer in another process), in the library's units (mm, N·mm; units.hpp converts).
///
/// Safety, as the arm's: a servo_cf travels with its stamp (mapped to ROS time and back,
/// units.hpp), so the device's CommandGuard refuses one older than its command_timeout (never
/// executed, counted); NaN/Inf wrenches are refused by DdsHaptic's guard before anything is sent
/// and, arriving from any other sender, by the transport's checks before the device (counted in
/// HapticServerStats::transport_refused). A reading that is not kOk is not published, so clients
/// see the silence and read the master stale, then disconnected.
///
/// Thread safety: HapticServer's thread and Cyclone's listener threads call the device
/// concurrently (HapticInterface implementations lock internally); every DdsHaptic method locks
/// an internal mutex. The devices' clocks must be the process's steady clock (stamps are mapped
/// from it).

#include <cstdint>
#include <memory>
#include <string>

#include "onlinesurg/adapters/dds/transport.hpp"
#include "onlinesurg/adapters/interfaces.hpp"

namespace onlinesurg::adapters_dds {

struct HapticServerOptions {
  /// default empty = the device's name(); ROS namespace of the topics without the leading '/'
  /// ("MTMR", "MTML"); must make valid topic names
  std::string name;
  /// default 1000 (the haptic rate); publishing rate of measured_cp and measured_cv, Hz, in
  /// [0, 10000]; 0 = no thread, the caller publishes with publish_once()
  double rate_hz = 1000.0;
  /// default empty; header.frame_id of the published samples
  std::string frame_id;
  /// checks on received servo_cf samples; defaults in ReceiveLimits
  ReceiveLimits limits;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What a HapticServer did (each field a snapshot of an atomic counter).
struct HapticServerStats {
  std::uint64_t published = 0;          ///< ticks that sent measured_cp (and measured_cv when kOk)
  std::uint64_t skipped = 0;            ///< ticks whose measured_cp was not kOk or not new
  std::uint64_t servo_cf = 0;           ///< servo_cf samples handed to the device
  std::uint64_t executed = 0;           ///< of those, accepted by the device
  std::uint64_t refused = 0;            ///< of those, refused by the device (stale, invalid, …)
  std::uint64_t transport_refused = 0;  ///< servo_cf samples refused by the transport's checks
};

class HapticServer {
 public:
  /// Serves `device` (not null); with rate_hz > 0 starts the publishing thread. Throws
  /// InvalidArgument for invalid options or a null device, IoError when Cyclone cannot create
  /// the endpoints.
  HapticServer(const Participant& participant, std::shared_ptr<adapters::HapticInterface> device,
               const HapticServerOptions& options = {});
  /// Stops the thread and the subscription (no callback runs after it returns).
  ~HapticServer();
  /// What the destructor does, earlier: nothing is published or executed after it returns, so
  /// stats() and the device's counters can be read as one consistent snapshot. Idempotent.
  void stop();
  HapticServer(const HapticServer&) = delete;
  HapticServer& operator=(const HapticServer&) = delete;

  /// Reads the device once and publishes its readings; false when measured_cp was not kOk or not
  /// new (nothing sent).
  bool publish_once();
  [[nodiscard]] HapticServerStats stats() const;
  /// Writers matched by the servo_cf subscription (a client is commanding).
  [[nodiscard]] std::uint32_t servo_cf_writers() const;
  /// Readers matched by the measured_cp publisher.
  [[nodiscard]] std::uint32_t measured_cp_readers() const;
  [[nodiscard]] const std::string& name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DdsHapticOptions {
  /// default "MTMR"; ROS namespace of the master without the leading '/' (dVRK names)
  std::string name = "MTMR";
  /// default empty; header.frame_id of the servo_cf commands
  std::string frame_id;
  /// timeouts of the reads and of the commands; defaults in SafetyOptions
  adapters::SafetyOptions safety{};
  /// checks on received samples; defaults in ReceiveLimits
  ReceiveLimits limits;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A remote haptic master as an adapters::HapticInterface. Reads never wait: the newest sample of
/// each topic with the status its arrival's age gives (nothing yet: kDisconnected). servo_cf
/// passes this side's CommandGuard (validity, age, link: measured_cp must read kOk) before it is
/// published; a command without a matched reader is not sent and counts as kDisconnected.
class DdsHaptic final : public adapters::HapticInterface {
 public:
  /// Throws InvalidArgument for invalid options, IoError when Cyclone cannot create the
  /// endpoints. `participant` must outlive the device.
  DdsHaptic(const Participant& participant, const DdsHapticOptions& options = {});
  ~DdsHaptic() override;
  DdsHaptic(const DdsHaptic&) = delete;
  DdsHaptic& operator=(const DdsHaptic&) = delete;

  [[nodiscard]] std::string name() const override;
  adapters::Sample<Eigen::Isometry3d> measured_cp() override;
  adapters::Sample<Vector6d> measured_cv() override;
  adapters::CommandStatus servo_cf(const adapters::WrenchCommand& command) override;
  [[nodiscard]] adapters::CommandCounters command_counters() const override;

  /// Publishes a zero wrench stamped now, whatever the link status and without the guard: letting
  /// go is never unsafe, and a master that comes back (or a bridge that buffers) must not find an
  /// old force. Not counted as a command. False when the write failed.
  bool release();
  /// Readers matched by the servo_cf publisher (the master is listening).
  [[nodiscard]] std::uint32_t servo_cf_readers() const;
  /// Receive counts of measured_cp.
  [[nodiscard]] SubscriberStats measured_cp_stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace onlinesurg::adapters_dds
