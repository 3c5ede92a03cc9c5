#pragma once
// What the recorder and aar-replay share: the list of data topics, CDR (de)serialization
// exactly as Fast DDS puts a sample on the wire (4-byte encapsulation header + plain
// CDR, XCDR1 for the @final types of aar.idl), and the IDL text embedded as MCAP schema.
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "aar/topics.h"
#include "aarPubSubTypes.h"  // the CDR codecs (topics.h only names them)

namespace aar::recorder {

template <class T>
struct Tag {
  using type = T;
};

/// Calls f(Tag<T>{}) for every data topic type (the control topics Join, Tick and
/// StepDone are the runtime's business and are not recorded).
template <class F>
void for_each_data_type(F&& f) {
  f(Tag<msg::TankerState>{});
  f(Tag<msg::DrogueState>{});
  f(Tag<msg::WindSample>{});
  f(Tag<msg::ReceiverState>{});
  f(Tag<msg::RelativeMeasurement>{});
  f(Tag<msg::GuidanceCommand>{});
  f(Tag<msg::DockingEvent>{});
  f(Tag<msg::TestSignal>{});
}

/// "aar/WindSample" or "WindSample" -> "aar/WindSample"; "" if it names no data topic.
std::string canonical_topic(const std::string& name);
/// Splits a comma-separated list of topic names into canonical names. Throws
/// std::invalid_argument naming `what` (a scenario key or option) on an unknown name.
std::vector<std::string> split_topics(const std::string& list, const std::string& what);

/// idl/aar.idl, embedded at build time (the MCAP schema data of every channel).
const std::string& idl_text();

/// Encodes/decodes one topic type; keeps its buffer between calls.
template <class T>
class CdrCodec {
 public:
  CdrCodec() : payload_(ps_.m_typeSize) {}
  /// Serialized sample with its encapsulation header; valid until the next call.
  const eprosima::fastrtps::rtps::SerializedPayload_t& encode(const T& s) {
    const uint32_t need = ps_.getSerializedSizeProvider(const_cast<T*>(&s))();
    if (payload_.max_size < need) payload_.reserve(need);
    payload_.length = 0;
    if (!ps_.serialize(const_cast<T*>(&s), &payload_))
      throw std::runtime_error(std::string("CDR serialization failed on ") + TopicTraits<T>::name);
    return payload_;
  }
  /// Decodes `n` bytes (encapsulation header included); false if they are not a valid T.
  bool decode(const uint8_t* data, size_t n, T& out) {
    if (payload_.max_size < n) payload_.reserve(static_cast<uint32_t>(n));
    std::memcpy(payload_.data, data, n);
    payload_.length = static_cast<uint32_t>(n);
    try {
      return ps_.deserialize(&payload_, &out);
    } catch (const std::exception&) {
      return false;
    }
  }

 private:
  typename TopicTraits<T>::PubSub ps_;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_;
};

/// MCAP timestamps: simulation time in nanoseconds.
inline uint64_t sim_time_ns(double t_s) { return t_s <= 0 ? 0 : static_cast<uint64_t>(std::llround(t_s * 1e9)); }

}  // namespace aar::recorder
