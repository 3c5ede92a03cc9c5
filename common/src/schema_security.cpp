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
  };
}

}  // namespace aar::schema
