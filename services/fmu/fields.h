#pragma once
// The topic fields an FMU variable can be mapped to: for every data topic an FMU may
// read or write, its scalar fields by dotted name ("probe_d.x", "valid", "phase"), each
// with the FMI type it maps to (Real, Integer, Boolean) and its unit as the IDL states
// it (idl/aar.idl; "1": dimensionless), and typed port adapters so the node can read
// and write samples without knowing the topic's C++ type. DDS-free (the generated data
// types only).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "aar/node.h"
#include "model_description.h"

namespace aar::fmu {

struct Field {
  std::string name;  // dotted, as in the IDL
  VarType type;      // Real, Integer or Boolean
  std::string unit;  // Real: "m", "m/s", "s", "rad", "rad/s", "N", "kg", "1"; else ""
  std::function<double(const void*)> get;
  std::function<void(void*, double)> set;
  double lo = -1e308, hi = 1e308;  // Integer: the values the field can hold (enum range, unsigned width)
};

/// Reads one topic's samples (declared with expect(key)).
class InPort {
 public:
  virtual ~InPort() = default;
  virtual void expect(uint32_t key) = 0;
  /// The sample with `key` stamped `k`; throws InputError if it is missing.
  virtual const void* at(uint32_t key, uint32_t k) const = 0;
};

/// Writes one topic's samples (declared with produces(key)).
class OutPort {
 public:
  virtual ~OutPort() = default;
  virtual void produces(uint32_t key) = 0;
  /// A fresh sample (every field zero / false) with its key field set to `key`.
  virtual std::shared_ptr<void> make(uint32_t key) const = 0;
  virtual void write(const void* sample) = 0;
};

struct Topic {
  std::string name;          // IDL type name, e.g. "ReceiverState"
  bool writable = false;     // an FMU may publish it (its key is one id field)
  std::vector<Field> fields;
  std::function<std::unique_ptr<InPort>(NodeContext&)> input;    // declares the input
  std::function<std::unique_ptr<OutPort>(NodeContext&)> output;  // declares the output (writable only)

  const Field* field(const std::string& name) const;
};

/// Every topic an FMU can be mapped to: DrogueState, ReceiverState, TankerState (read),
/// RelativeMeasurement, GuidanceCommand (read and write).
const std::vector<Topic>& topics();
const Topic* topic(const std::string& name);

}  // namespace aar::fmu
