#pragma once
// The live source of the viewer: a DDS participant that only reads (no writer, no Join:
// not on the roster, the time master never waits for it). Its readers are best-effort,
// keep-last 1, volatile, so a writer never waits for it and it only ever sees the
// newest sample of each key; whatever it does not take in time is overwritten.
#include <memory>
#include <string>

#include "aar/dds.h"
#include "aar/scenario.h"
#include "scene.h"

namespace aar::viewer {

class Live {
 public:
  /// Joins the scenario's domain with its QoS profile as participant `name`; secure runs
  /// use the identity `name` from the run's material (deploy/aar certs).
  Live(const Scenario& sc, const std::string& name, std::shared_ptr<spdlog::logger> log);
  ~Live();
  /// Takes what arrived into `scene` (samples of this run only). Returns the count.
  size_t poll(Scene& scene);

 private:
  template <class T>
  dds::DataReader* reader();
  uint32_t run_id_;
  Participant dds_;
  dds::Subscriber* sub_ = nullptr;
  dds::DataReader* tanker_ = nullptr;
  dds::DataReader* drogue_ = nullptr;
  dds::DataReader* receiver_ = nullptr;
  dds::DataReader* command_ = nullptr;
  dds::DataReader* event_ = nullptr;
};

}  // namespace aar::viewer
