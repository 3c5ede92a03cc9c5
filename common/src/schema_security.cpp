#include "aar/schema.h"

namespace aar::schema {

// Owner: the security work (deploy/security/README.md). DDS Security (OMG DDS-SECURITY
// 1.1 builtin plugins, as shipped by Debian's Fast DDS 2.9): PKI-DH authentication,
// Access-Permissions access control, AES-GCM-GMAC cryptography. The material (CA,
// identities, signed governance and permissions) is made by `deploy/aar certs DIR`.
std::vector<Param> security_section() {
  using T = Type;
  return {
      {"security", T::Section, "", 0, 0, "",
       "DDS Security for the run (`security: {enabled: true, dir: DIR}`; material from `deploy/aar certs DIR`)"},
      {"security.enabled", T::Bool, "false", 0, 0, "",
       "every participant authenticates, is access-controlled and encrypts with the material in security.dir"},
      {"security.dir", T::String, "\"\"", 0, 0, "",
       "folder made by `deploy/aar certs DIR --scenario FILE` (relative: to the working directory); each "
       "participant uses DIR/participants/<its roster name>/"},
      {"security.handshake_timeout_s", T::Float, "3", 0.5, 60, "s",
       "a participant whose DDS Security handshake with a roster participant of a lower index has not "
       "completed this long after it saw it re-creates its DDS participant (idl/PROTOCOL.md \"Secure start\")"},
      {"security.max_recreations", T::Int, "4", 0, 20, "",
       "re-creations of the DDS participant before a participant waits for the join timeout instead"},
  };
}

}  // namespace aar::schema
