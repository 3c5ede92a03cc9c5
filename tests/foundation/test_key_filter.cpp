// Key filters (idl/PROTOCOL.md "Key filters"): a reader that waits for some keys of a
// topic only is not sent the others. The key is read from the serialized sample, so the
// first tests check that reading against the generated types' own serialization (both
// byte orders, every keyed data type); the DDS tests write samples of five keys and
// check what each reader got: a filtered reader exactly the keys it was not told to drop
// (a key outside the list always passes, so that the reader's own checks still refuse
// and count it), an unfiltered reader everything, also when both match only after the
// samples were written (TRANSIENT_LOCAL: the participant that joins last before INIT
// still receives every sample). Domains 86-87.
#include <gtest/gtest.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <chrono>
#include <map>
#include <set>
#include <thread>
#include <vector>

#include "aar/dds.h"
#include "aar/topics.h"

namespace {

using namespace aar;

// Serialized as Fast DDS puts it on the wire: encapsulation, then the sample (plain CDR).
template <class T>
std::vector<unsigned char> serialize(const T& s, eprosima::fastcdr::Cdr::Endianness e) {
  std::vector<char> buf(64 * 1024);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr cdr(fb, e, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  s.serialize(cdr);
  return std::vector<unsigned char>(buf.begin(), buf.begin() + static_cast<long>(cdr.getSerializedDataLength()));
}

template <class T>
void expect_key_read_back(const T& s) {
  for (auto e : {eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS, eprosima::fastcdr::Cdr::BIG_ENDIANNESS}) {
    const auto bytes = serialize(s, e);
    const auto k = payload_key(TopicTraits<T>::type_name, bytes.data(), bytes.size());
    ASSERT_TRUE(k.has_value()) << TopicTraits<T>::name;
    EXPECT_EQ(*k, TopicTraits<T>::key(s)) << TopicTraits<T>::name << (e ? " little" : " big") << " endian";
  }
}

void stamp(msg::Stamp& h, uint32_t step) {
  h.run_id(0xdeadbeef);
  h.step(step);
  h.sim_time(0.01 * step);
}

TEST(KeyFilter, ReadsTheKeyOfEverySerializedDataTypeInBothByteOrders) {
  msg::WindSample w;
  stamp(w.header(), 77);
  w.kind(msg::BODY_RECEIVER);
  w.body_id(513);
  w.points().resize(21);
  expect_key_read_back(w);
  w.kind(msg::BODY_DROGUE);
  w.body_id(2);
  expect_key_read_back(w);
  msg::TankerState t;
  stamp(t.header(), 5);
  t.tanker_id(1);
  expect_key_read_back(t);
  msg::DrogueState d;
  stamp(d.header(), 6);
  d.drogue_id(300);
  d.hose_nodes_ned().resize(20);
  expect_key_read_back(d);
  msg::ReceiverState r;
  stamp(r.header(), 7);
  r.receiver_id(65535);
  expect_key_read_back(r);
  msg::RelativeMeasurement m;
  stamp(m.header(), 8);
  m.receiver_id(4);
  expect_key_read_back(m);
  msg::GuidanceCommand g;
  stamp(g.header(), 9);
  g.receiver_id(8);
  expect_key_read_back(g);
  msg::DockingEvent ev;
  stamp(ev.header(), 10);
  ev.receiver_id(3);
  expect_key_read_back(ev);
  msg::TestSignal ts;
  stamp(ts.header(), 11);
  ts.participant(42);
  expect_key_read_back(ts);
}

TEST(KeyFilter, APayloadThatIsNotPlainCdrHasNoKey) {
  const unsigned char short_one[] = {0, 1, 0, 0, 1, 2, 3};
  EXPECT_FALSE(payload_key("aar::msg::TestSignal", short_one, sizeof short_one).has_value());
  std::vector<unsigned char> pl_cdr(64, 0);
  pl_cdr[1] = 3;  // PL_CDR_LE: parameter lists, not a @final type
  EXPECT_FALSE(payload_key("aar::msg::TestSignal", pl_cdr.data(), pl_cdr.size()).has_value());
}

TEST(KeyFilter, ExpressionIsAListOfKeysAndAnythingElseIsRefusedNamingIt) {
  EXPECT_EQ(parse_key_filter("1,2,65537"), (std::vector<uint32_t>{1, 2, 65537}));
  EXPECT_EQ(parse_key_filter("7"), (std::vector<uint32_t>{7}));
  try {
    parse_key_filter("1,,x");
    FAIL() << "no error";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("'1,,x'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_key_filter("1, 2"), DdsError);
  EXPECT_THROW(parse_key_filter("-1"), DdsError);
}

// Takes from `r` until `n` samples arrived or 20 s passed; returns (key, stamp) pairs.
std::set<std::pair<uint32_t, uint32_t>> take_samples(aar::dds::DataReader* r, size_t n) {
  std::set<std::pair<uint32_t, uint32_t>> got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (got.size() < n && std::chrono::steady_clock::now() < until) {
    take_all<msg::TestSignal>(r, [&](const msg::TestSignal& s, const aar::dds::SampleInfo&) {
      got.insert({s.participant(), s.header().step()});
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Anything that would still come (a dropped key) has had the same time to arrive.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  take_all<msg::TestSignal>(r, [&](const msg::TestSignal& s, const aar::dds::SampleInfo&) {
    got.insert({s.participant(), s.header().step()});
  });
  return got;
}

std::set<std::pair<uint32_t, uint32_t>> expected(const std::vector<uint32_t>& keys, uint32_t from, uint32_t to) {
  std::set<std::pair<uint32_t, uint32_t>> e;
  for (auto k : keys)
    for (uint32_t s = from; s < to; ++s) e.insert({k, s});
  return e;
}

void write_steps(aar::dds::DataWriter* w, const std::vector<uint32_t>& keys, uint32_t from, uint32_t to) {
  for (uint32_t s = from; s < to; ++s)
    for (auto k : keys) {
      msg::TestSignal ts;
      stamp(ts.header(), s);
      ts.participant(static_cast<uint16_t>(k));
      ts.value(k * 1000 + s);
      write_sample(w, ts);
    }
}

// Keys 1, 2, 3, 4 are "the scenario's", 42 is not: the filtered reader drops 2 and 3.
const std::vector<uint32_t> kWritten = {1, 2, 3, 4, 42};

TEST(KeyFilter, AFilteredReaderReceivesOnlyItsKeysAndAPlainOneEverything) {
  Participant writer(86, "local", "writer");
  Participant filtered(86, "local", "filtered");
  Participant plain(86, "local", "plain");
  auto* w = writer.writer<msg::TestSignal>();
  auto* rf = filtered.reader_without<msg::TestSignal>({2, 3});
  auto* rp = plain.reader_without<msg::TestSignal>({});
  // Matched before the writes: wait until the writer sees both readers.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  eprosima::fastdds::dds::PublicationMatchedStatus st;
  while (std::chrono::steady_clock::now() < until) {
    w->get_publication_matched_status(st);
    if (st.current_count >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(st.current_count, 2) << "the readers never matched";
  write_steps(w, kWritten, 0, 10);
  EXPECT_EQ(take_samples(rf, 30), expected({1, 4, 42}, 0, 10));
  EXPECT_EQ(take_samples(rp, 50), expected(kWritten, 0, 10));
}

TEST(KeyFilter, ReadersThatMatchAfterTheWritesStillGetEverySampleOfTheirKeys) {
  Participant writer(87, "local", "writer");
  auto* w = writer.writer<msg::TestSignal>();
  write_steps(w, kWritten, 0, 10);  // before any reader exists (INIT written early)
  Participant filtered(87, "local", "filtered");
  Participant plain(87, "local", "plain");
  auto* rf = filtered.reader_without<msg::TestSignal>({2, 3});
  auto* rp = plain.reader_without<msg::TestSignal>({});
  EXPECT_EQ(take_samples(rf, 30), expected({1, 4, 42}, 0, 10));
  EXPECT_EQ(take_samples(rp, 50), expected(kWritten, 0, 10));
  // And what comes after the match, too.
  write_steps(w, kWritten, 10, 12);
  EXPECT_EQ(take_samples(rf, 6), expected({1, 4, 42}, 10, 12));
  EXPECT_EQ(take_samples(rp, 10), expected(kWritten, 10, 12));
}

}  // namespace
