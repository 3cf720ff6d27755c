// srq-replay: publishes a recording's point clouds (rt/points, PointCloud2) and ego states
// (rt/ego_state) over DDS at a fixed rate, in the recording format of `srq process`
// (srq/services/recording.hpp). For each frame the ego state goes out first, then the cloud,
// both with the same header.stamp. By default it first waits until a reader (the perception
// service) is matched on both topics: clouds are volatile, so a cloud published before the
// service's readers exist is lost. --fault KIND@FRAME injects sensor faults (dropped frames,
// duplicated and out-of-order stamps, sparse and half clouds, stalls; sensor_faults.hpp).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <thread>

#include "srq/base/clock.hpp"
#include "srq/base/errors.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/dds/sensor_faults.hpp"
#include "srq/services/dds/service_main.hpp"
#include "srq/services/dds/signals.hpp"
#include "srq/services/dds/topics.hpp"
#include "srq/services/dds/writer.hpp"
#include "srq/services/recording.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct ReplayOptions {
  std::string recording_dir;
  double rate_hz = 10.0;
  int loops = 1;
  double duration_s = 0.0;
  bool restamp = false;
  std::optional<int> domain_id;
  std::string partition;
  int wait_readers = 1;
  double wait_timeout_s = 30.0;
  int depth = 10;
  double settle_s = 0.5;
  double linger_s = 1.0;
  std::vector<std::string> fault_texts;
};

void addOptions(CLI::App& app, ReplayOptions& o) {
  app.add_option("--recording", o.recording_dir, "recording directory (or its recording.yaml)")
      ->required();
  app.add_option("--rate", o.rate_hz, "[Hz] frames per second")->check(CLI::PositiveNumber);
  app.add_option("--loops", o.loops, "play the recording this many times")
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", o.duration_s,
                 "[s] loop the recording for this long instead of --loops (0 = off)");
  app.add_flag("--restamp", o.restamp,
               "stamp every frame with the wall clock at publication (latency measurements)");
  srq::dds::addDomainOptions(app, o.domain_id, o.partition);
  app.add_option("--wait-readers", o.wait_readers,
                 "wait until this many readers are matched on rt/points and on rt/ego_state "
                 "before publishing (0: publish at once)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wait-timeout", o.wait_timeout_s, "[s] bound of --wait-readers")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--depth", o.depth, "KEEP_LAST history depth")->check(CLI::PositiveNumber);
  app.add_option("--settle", o.settle_s,
                 "[s] pause between the readers' match and the first frame: a BEST_EFFORT reader "
                 "drops the samples of a writer it has not discovered yet, and the two sides "
                 "finish discovery at different times")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--linger", o.linger_s,
                 "[s] keep the writers alive this long after the last frame (and its "
                 "acknowledgements): a BEST_EFFORT reader acknowledges nothing, and a writer "
                 "deleted right after its last write can take that frame's fragments with it")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--fault", o.fault_texts,
                 "inject a sensor fault at published frame K (from 0, across loops; repeatable): "
                 "drop@K (cloud lost, ego state sent), duplicate@K, swap@K (K and K+1 out of "
                 "order), sparse@K (10 points), half@K (azimuths [0, 180) deg removed), "
                 "stall@K[:S] (nothing for S s, default 2, before K)");
}

/// Every cloud of the recording, read and converted once: publication timing must not depend
/// on the disk.
struct ReplayClouds {
  std::string frame_id;
  std::vector<srq::PointCloud> raw;
  std::vector<srq::dds::PointCloud2Message> messages;
};

ReplayClouds readClouds(const srq::services::Recording& rec) {
  ReplayClouds c;
  c.frame_id = rec.clouds_in_ego_frame ? "base_link" : "lidar";
  for (const srq::services::RecordingFrame& f : rec.frames) {
    c.raw.push_back(f.loadCloud());
    c.messages.push_back(srq::dds::toPointCloud2(c.raw.back(), {0.0, c.frame_id}));
  }
  return c;
}

using PointsWriter = srq::dds::Writer<srq::dds::msg::PointCloud2>;
using EgoWriter = srq::dds::Writer<srq::dds::msg::EgoState>;

/// Waits for --wait-readers readers on both topics. False when interrupted.
/// @throws IoError when they are not there within --wait-timeout.
bool waitForReaders(const PointsWriter& w_points, const EgoWriter& w_ego, const ReplayOptions& o,
                    const std::atomic<bool>& stop) {
  namespace topics = srq::dds::topics;
  const auto want = static_cast<std::size_t>(o.wait_readers);
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(o.wait_timeout_s));
  std::fprintf(stderr, "srq-replay: waiting for %d reader(s) on %s and %s (up to %.0f s) ...\n",
               o.wait_readers, topics::kPoints, topics::kEgoState, o.wait_timeout_s);
  while ((w_points.matchedReaders() < want || w_ego.matchedReaders() < want) &&
         Clock::now() < deadline && !stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (stop.load()) {
    return false;
  }
  if (w_points.matchedReaders() < want || w_ego.matchedReaders() < want) {
    throw srq::IoError(
        "no perception service after " + std::to_string(std::lround(o.wait_timeout_s)) +
        " s: " + std::to_string(w_points.matchedReaders()) + " reader(s) on " + topics::kPoints +
        ", " + std::to_string(w_ego.matchedReaders()) + " on " + topics::kEgoState + ", wanted " +
        std::to_string(o.wait_readers) +
        " (start srq-perception-service with the same CYCLONEDDS_URI, domain and partition, "
        "or pass --wait-readers 0 to publish without readers)");
  }
  return true;
}

/// The edited clouds of the faulty frames by step index, made before the clock starts.
std::map<std::size_t, srq::dds::PointCloud2Message> editedClouds(
    const std::vector<srq::dds::ReplayStep>& steps, const ReplayClouds& clouds,
    const srq::services::Recording& rec) {
  const std::size_t n = rec.frames.size();
  std::map<std::size_t, srq::dds::PointCloud2Message> edited;
  for (std::size_t j = 0; j < steps.size(); ++j) {
    const srq::dds::ReplayStep& st = steps[j];
    if (st.edit == srq::dds::CloudEdit::kNone) {
      continue;
    }
    const srq::PointCloud& c = clouds.raw[st.frame % n];
    edited.emplace(
        j, srq::dds::toPointCloud2(st.edit == srq::dds::CloudEdit::kSparse
                                       ? srq::dds::sparseCloud(c)
                                       : srq::dds::halfAzimuthCloud(c, rec.sensorOriginCloud()),
                                   {0.0, clouds.frame_id}));
  }
  return edited;
}

/// Publishes the schedule at --rate: per step the ego state, then the cloud (unless dropped),
/// with the same stamp. Returns the number of clouds published.
std::size_t publish(const srq::services::Recording& rec, ReplayClouds& clouds,
                    const std::vector<srq::dds::ReplayStep>& steps, const ReplayOptions& o,
                    PointsWriter& w_points, EgoWriter& w_ego, const std::atomic<bool>& stop) {
  const std::size_t n = rec.frames.size();
  const double span_s = rec.frames.back().stamp_s - rec.frames.front().stamp_s;
  const double loop_shift_s =
      span_s + (n > 1 ? span_s / static_cast<double>(n - 1) : 1.0 / o.rate_hz);
  std::map<std::size_t, srq::dds::PointCloud2Message> edited = editedClouds(steps, clouds, rec);
  const auto period = std::chrono::duration<double>(1.0 / o.rate_hz);
  auto t0 = Clock::now();
  std::size_t published = 0;
  for (std::size_t j = 0; j < steps.size() && !stop.load(); ++j) {
    const srq::dds::ReplayStep& st = steps[j];
    if (st.pause_before_s > 0.0) {
      std::fprintf(stderr, "srq-replay: fault: stall of %.1f s before frame %zu\n",
                   st.pause_before_s, st.slot);
      t0 += std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(st.pause_before_s));
    }
    std::this_thread::sleep_until(
        t0 + std::chrono::duration_cast<Clock::duration>(period * static_cast<double>(st.slot)));
    if (stop.load()) {
      break;
    }
    const std::size_t k = st.frame;
    const std::size_t i = k % n;
    const srq::services::RecordingFrame& f = rec.frames[i];
    const std::size_t loop = k / n;  // how many times the recording has played before
    const double stamp =
        o.restamp ? srq::wallNow() : f.stamp_s + loop_shift_s * static_cast<double>(loop);
    srq::dds::StampedEgoState ego;
    ego.stamp_s = stamp;
    ego.pose_map = f.ego_pose_map;
    ego.speed_mps = f.speed_mps;
    ego.accel_mps2 = f.accel_mps2;
    srq::dds::EgoStateMessage em = srq::dds::toEgoStateMessage(ego, "map");
    w_ego.write(em.view());
    if (!st.cloud) {
      std::fprintf(stderr, "srq-replay: fault: frame %zu: cloud dropped (ego state sent)\n", k);
      continue;
    }
    const auto e = edited.find(j);
    srq::dds::PointCloud2Message& cm = e != edited.end() ? e->second : clouds.messages[i];
    cm.header.stamp_s = stamp;
    w_points.write(cm.view());
    ++published;
  }
  return published;
}

int replay(const ReplayOptions& o) {
  const auto& stop = srq::dds::installStopSignals();
  const srq::services::Recording rec = srq::services::loadRecording(o.recording_dir);
  if (rec.frames.empty()) {
    throw srq::InputError(rec.manifest_file + ": no frames");
  }
  std::vector<srq::dds::SensorFault> faults;
  for (const std::string& t : o.fault_texts) {
    faults.push_back(srq::dds::parseSensorFault(t));
  }
  ReplayClouds clouds = readClouds(rec);
  srq::dds::Participant participant(srq::dds::domainOption(o.domain_id));
  namespace topics = srq::dds::topics;
  srq::dds::Topic<srq::dds::msg::PointCloud2> t_points(participant, topics::kPoints);
  srq::dds::Topic<srq::dds::msg::EgoState> t_ego(participant, topics::kEgoState);
  PointsWriter w_points(participant, t_points,
                        topics::qosFor(topics::kPoints, o.depth, o.partition));
  EgoWriter w_ego(participant, t_ego, topics::qosFor(topics::kEgoState, o.depth, o.partition));
  if (o.wait_readers > 0 && !waitForReaders(w_points, w_ego, o, stop)) {
    std::printf("srq-replay: published 0 frames of %s (interrupted)\n", rec.name.c_str());
    return 0;
  }
  if (o.wait_readers > 0 && o.settle_s > 0.0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(o.settle_s));
  }
  const std::size_t n = rec.frames.size();
  const std::size_t total = o.duration_s > 0.0
                                ? static_cast<std::size_t>(std::llround(o.duration_s * o.rate_hz))
                                : n * static_cast<std::size_t>(o.loops);
  const std::vector<srq::dds::ReplayStep> steps = srq::dds::replaySchedule(total, faults);
  const std::size_t published = publish(rec, clouds, steps, o, w_points, w_ego, stop);
  // RELIABLE: let the readers acknowledge the tail before the writers go away.
  w_points.waitForAcks(std::chrono::seconds(10));
  w_ego.waitForAcks(std::chrono::seconds(10));
  // The summary before the linger: a script that reads it need not wait for the linger.
  std::printf("srq-replay: published %zu frames of %s (%zu clouds) at %.2f Hz%s\n", published,
              rec.name.c_str(), n, o.rate_hz, stop.load() ? " (interrupted)" : "");
  std::fflush(stdout);
  const auto linger_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(o.linger_s));
  while (!stop.load() && Clock::now() < linger_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ReplayOptions options;
  return srq::dds::runToolMain(
      argc, argv, "srq-replay",
      "publishes a recording's clouds (rt/points) and ego states (rt/ego_state) over DDS. Stamps "
      "are the recording's (shifted by whole recording spans when looping) unless --restamp.",
      [&](CLI::App& app) { addOptions(app, options); }, [&] { return replay(options); });
}
