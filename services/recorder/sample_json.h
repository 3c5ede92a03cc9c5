#pragma once
// Recorded samples as JSON values (aar-mcap export): every field of idl/aar.idl by its IDL
// name, in IDL order (ordered_json),
// nested as in the IDL; enums by enumerator name, sequences as arrays, strings as
// strings, doubles exactly (nlohmann prints the shortest text that reads back to the
// same double; a non-finite double becomes null). The field lists below follow
// idl/aar.idl member by member; tests/recorder (McapTool.*) compares every decoded field
// with the independent Node.js decoder's, which reads only the IDL embedded in the file,
// so a field added to the IDL and not here fails that test.
// In aar::msg, not aar::recorder (the one exception to the README's namespace rule):
// nlohmann::json finds to_json by argument-dependent lookup in the type's namespace.
#include <nlohmann/json.hpp>

#include "aar/topics.h"

namespace aar::msg {
void to_json(nlohmann::ordered_json& j, const Vec3& v);
void to_json(nlohmann::ordered_json& j, const Stamp& v);
void to_json(nlohmann::ordered_json& j, const WindPoint& v);
void to_json(nlohmann::ordered_json& j, const WindSample& v);
void to_json(nlohmann::ordered_json& j, const TankerState& v);
void to_json(nlohmann::ordered_json& j, const DrogueState& v);
void to_json(nlohmann::ordered_json& j, const ReceiverState& v);
void to_json(nlohmann::ordered_json& j, const RelativeMeasurement& v);
void to_json(nlohmann::ordered_json& j, const GuidanceCommand& v);
void to_json(nlohmann::ordered_json& j, const DockingEvent& v);
void to_json(nlohmann::ordered_json& j, const TestSignal& v);
}  // namespace aar::msg
