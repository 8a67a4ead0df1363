// A DDS subscriber of another vendor (eProsima Fast DDS), built from conelab_msgs.idl — the ROS 2
// face of the streams — to check that a rig publishing with ROS 2's names (dds.ros2_names) is
// read by the names ROS 2 tools use: topic rt/conelab/tilt, type
// conelab_msgs::msg::dds_::TiltSample_. Prints one JSON line of what it received.
//
//   fastdds_peer DOMAIN tilt|status TOPIC COUNT TIMEOUT_S
//   (FASTRTPS_DEFAULT_PROFILES_FILE=tests/interop/fastdds-loopback.xml: loopback only)
// It stops after COUNT samples or TIMEOUT_S; COUNT 0: reads for the whole TIMEOUT_S.
// Exit status: 0 when COUNT samples (COUNT 0: any) arrived, 3 when fewer did, 2 bad arguments.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "conelab_msgsPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
namespace msgs = conelab_msgs::msg::dds_;

// What arrived: the count, the rigs, and for tilt samples the largest |true roll| [rad].
struct Received {
  std::mutex mutex;
  long samples = 0;
  std::set<std::string> rig_ids;
  double max_abs_true_roll_rad = 0.0;
  std::atomic<int> matched{0};
};

template <typename Sample>
class Listener : public fdds::DataReaderListener {
 public:
  explicit Listener(Received* out) : out_(out) {}
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    out_->matched = s.current_count;
  }
  void on_data_available(fdds::DataReader* reader) override {
    Sample sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(out_->mutex);
      ++out_->samples;
      out_->rig_ids.insert(sample.rig_id().to_string());
      Note(sample);
    }
  }

 private:
  void Note(const msgs::TiltSample_& t) {
    out_->max_abs_true_roll_rad = std::max(out_->max_abs_true_roll_rad, std::fabs(t.true_roll_rad()));
  }
  void Note(const msgs::RigStatus_&) {}
  Received* out_;
};

template <typename Sample, typename PubSub>
int Run(int domain, const char* topic_name, long count, double timeout_s) {
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant = factory->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
  if (participant == nullptr) {
    std::fprintf(stderr, "fastdds_peer: no participant\n");
    return 1;
  }
  fdds::TypeSupport type(new PubSub());
  type.register_type(participant);
  fdds::Topic* topic = participant->create_topic(topic_name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;  // matches best-effort and reliable writers
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1000;
  Received received;
  Listener<Sample> listener(&received);
  fdds::DataReader* reader = subscriber->create_datareader(topic, qos, &listener);
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < timeout_s) {
    {
      std::lock_guard<std::mutex> lock(received.mutex);
      if (count > 0 && received.samples >= count) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  subscriber->delete_datareader(reader);
  std::lock_guard<std::mutex> lock(received.mutex);
  std::string rigs;
  for (const std::string& r : received.rig_ids) rigs += (rigs.empty() ? "\"" : ", \"") + r + "\"";
  std::printf("{\"type\": \"%s\", \"topic\": \"%s\", \"matched\": %d, \"samples\": %ld, \"rig_ids\": [%s], "
              "\"max_abs_true_roll_rad\": %.17g}\n",
              type.get_type_name().c_str(), topic_name, received.matched.load(), received.samples, rigs.c_str(),
              received.max_abs_true_roll_rad);
  participant->delete_subscriber(subscriber);
  participant->delete_topic(topic);
  factory->delete_participant(participant);
  return received.samples >= std::max(count, 1L) ? 0 : 3;
}

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: fastdds_peer DOMAIN tilt|status TOPIC COUNT TIMEOUT_S\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const std::string kind = argv[2];
  const long count = std::atol(argv[4]);
  const double timeout_s = std::atof(argv[5]);
  if (kind == "tilt") return Run<msgs::TiltSample_, msgs::TiltSample_PubSubType>(domain, argv[3], count, timeout_s);
  if (kind == "status") return Run<msgs::RigStatus_, msgs::RigStatus_PubSubType>(domain, argv[3], count, timeout_s);
  std::fprintf(stderr, "fastdds_peer: kind must be tilt or status, got %s\n", kind.c_str());
  return 2;
}
