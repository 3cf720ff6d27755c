// The RAII DDS layer (participant, topic, reader, writer, waitset, QoS) against real Cyclone DDS
// in one process: two participants on a per-process domain and partition.

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <vector>

#include "dds/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/dds/reader.hpp"
#include "srq/services/dds/waitset.hpp"
#include "srq/services/dds/writer.hpp"

namespace srq::dds {
namespace {

using namespace std::chrono_literals;

class DdsLayer : public ::testing::Test {
 protected:
  void SetUp() override { test::useLoopbackConfig(); }
  std::uint32_t domain_ = test::testDomain();
  std::string partition_ = test::uniquePartition("layer");
  Qos qos(Qos q) { return q.partition(partition_); }
};

// Waits (bounded) for at least `n` samples, collecting them with `take`.
template <typename T, typename F>
void drain(WaitSet& ws, Reader<T>& reader, std::size_t n, F&& on_sample) {
  std::size_t got = 0;
  for (int i = 0; i < 100 && got < n; ++i) {
    ws.wait(100ms);
    got += reader.take(on_sample);
  }
}

TEST_F(DdsLayer, MegabyteImageCrossesParticipantsIntact) {
  Participant pub_p(domain_);
  Participant sub_p(domain_);
  Topic<msg::Image> pub_t(pub_p, "rt/occlusion_risk");
  Topic<msg::Image> sub_t(sub_p, "rt/occlusion_risk");
  Writer<msg::Image> writer(pub_p, pub_t, qos(Qos::standard(2)));
  Reader<msg::Image> reader(sub_p, sub_t, qos(Qos::standard(2)));
  WaitSet ws(sub_p);
  ws.attach(reader);
  ASSERT_TRUE(writer.waitForReaders(1, 10s));

  // 500 x 500 32FC1 = 1 MB, value = linear index.
  GridGeometry g;
  g.width = 500;
  g.height = 500;
  FloatGrid risk = FloatGrid::zeros(g);
  for (std::size_t i = 0; i < risk.values.size(); ++i) {
    risk.values[i] = static_cast<float>(i);
  }
  ImageMessage img = toRiskImage(risk, {42.0, "map"});
  writer.write(img.view());

  std::vector<FloatGrid> received;
  drain(ws, reader, 1, [&](const msg::Image& m, const SampleInfo& info) {
    EXPECT_GT(info.source_timestamp_ns, 0);
    EXPECT_EQ(m.step, 2000U);
    received.push_back(fromRiskImage(m, g));
  });
  ASSERT_EQ(received.size(), 1U);
  EXPECT_EQ(received[0].values, risk.values);
}

// The sensor-input reader (BEST_EFFORT, VOLATILE) matches a ROS 2 sensor-data writer and a
// RELIABLE, TRANSIENT_LOCAL one (srq-replay's); a RELIABLE reader never matches a BEST_EFFORT
// writer, which is why the services read clouds and ego poses with sensorData().
TEST_F(DdsLayer, SensorDataReaderMatchesBestEffortAndReliableWriters) {
  Participant p(domain_);
  Topic<msg::EgoState> topic(p, "rt/ego_state");
  Reader<msg::EgoState> sensor_reader(p, topic, qos(Qos::sensorData(5)));
  Reader<msg::EgoState> reliable_reader(p, topic, qos(Qos::standard(5)));
  Writer<msg::EgoState> best_effort_writer(p, topic, qos(Qos::sensorData(5)));
  Writer<msg::EgoState> reliable_writer(p, topic, qos(Qos::latched(5)));
  ASSERT_TRUE(sensor_reader.waitForWriters(2, 10s));
  ASSERT_TRUE(reliable_reader.waitForWriters(1, 10s));
  EXPECT_EQ(sensor_reader.matchedWriters(), 2U);
  EXPECT_EQ(best_effort_writer.matchedReaders(), 1U);  // the sensor reader only
  EXPECT_EQ(reliable_writer.matchedReaders(), 2U);
  EXPECT_EQ(reliable_reader.matchedWriters(), 1U);
}

TEST_F(DdsLayer, TransientLocalGivesLateJoinerTheLastSample) {
  Participant p(domain_);
  Topic<msg::ServiceStatus> topic(p, "rt/srq/status");
  Writer<msg::ServiceStatus> writer(p, topic, qos(Qos::latched(1)));
  for (std::uint64_t k = 1; k <= 3; ++k) {
    ServiceStatusMessage s;
    s.header.stamp_s = static_cast<double>(k);
    s.node = "n";
    s.published = k;
    writer.write(s.view());
  }
  Participant late(domain_);
  Topic<msg::ServiceStatus> late_topic(late, "rt/srq/status");
  Reader<msg::ServiceStatus> reader(late, late_topic, qos(Qos::latched(1)));
  WaitSet ws(late);
  ws.attach(reader);
  std::vector<std::uint64_t> got;
  drain(ws, reader, 1,
        [&](const msg::ServiceStatus& m, const SampleInfo&) { got.push_back(m.published); });
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0], 3U);  // KEEP_LAST 1: only the newest
}

TEST_F(DdsLayer, ReliableKeepLastDeliversEveryMessageInOrder) {
  Participant pub_p(domain_);
  Participant sub_p(domain_);
  Topic<msg::EgoState> pt(pub_p, "rt/ego_state");
  Topic<msg::EgoState> st(sub_p, "rt/ego_state");
  Writer<msg::EgoState> writer(pub_p, pt, qos(Qos::standard(50)));
  Reader<msg::EgoState> reader(sub_p, st, qos(Qos::standard(50)));
  WaitSet ws(sub_p);
  ws.attach(reader);
  ASSERT_TRUE(writer.waitForReaders(1, 10s));
  for (int k = 0; k < 40; ++k) {
    EgoStateMessage m;
    m.header.stamp_s = 1.0 + 0.1 * k;
    m.speed_mps = k;
    writer.write(m.view());
  }
  std::vector<double> speeds;
  drain(ws, reader, 40,
        [&](const msg::EgoState& m, const SampleInfo&) { speeds.push_back(m.speed_mps); });
  ASSERT_EQ(speeds.size(), 40U);
  for (int k = 0; k < 40; ++k) {
    EXPECT_EQ(speeds[static_cast<std::size_t>(k)], k);
  }
}

TEST_F(DdsLayer, LoanIsReturnedWhenTheCallbackThrows) {
  Participant p(domain_);
  Topic<msg::EgoState> t(p, "rt/ego_state");
  Writer<msg::EgoState> writer(p, t, qos(Qos::standard(10)));
  Reader<msg::EgoState> reader(p, t, qos(Qos::standard(10)));
  WaitSet ws(p);
  ws.attach(reader);
  EgoStateMessage m;
  m.header.stamp_s = 1.0;
  writer.write(m.view());
  ws.wait(5s);
  EXPECT_THROW(
      reader.take([](const msg::EgoState&, const SampleInfo&) { throw ValidationError("bad"); }),
      ValidationError);
  m.header.stamp_s = 2.0;
  writer.write(m.view());
  std::size_t n = 0;
  drain(ws, reader, 1, [&](const msg::EgoState&, const SampleInfo&) { ++n; });
  EXPECT_EQ(n, 1U);
}

TEST_F(DdsLayer, ImpossibleDomainIsAnIoErrorNamingTheDomain) {
  // DDSI maps domain ids to UDP ports (7400 + 250 d): 1000 is out of range.
  try {
    Participant p(1000U);
    FAIL() << "participant on domain 1000 created";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("domain 1000"), std::string::npos) << e.what();
  }
}

TEST_F(DdsLayer, WakeReleasesAWait) {
  Participant p(domain_);
  WaitSet ws(p);
  ws.wake();
  EXPECT_EQ(ws.wait(10s), 1);   // the guard condition, not the timeout
  EXPECT_EQ(ws.wait(10ms), 0);  // the wake was consumed
}

TEST(DdsQos, RejectsZeroDepth) { EXPECT_THROW(Qos().keepLast(0), InvalidArgument); }

}  // namespace
}  // namespace srq::dds
