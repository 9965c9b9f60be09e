#ifndef OBJMEM_CLI_SERVER_FLAG_NAMES_H_
#define OBJMEM_CLI_SERVER_FLAG_NAMES_H_

// objmem-server's one mapping from option fields to flags, for messages:
// the rooms below cli name the fields they check (ServerOptions' paths:
// "tls.cert", "storage.database", "http_listen", ...); objmem-server says
// them as the flags a person typed.

#include "absl/status/status.h"

namespace objmem::cli {

// `status` with every field name in its message replaced by its flag
// ("tls.cert and tls.key go together" -> "--tls-cert and --tls-key go
// together"); its code and payloads unchanged. A name counts only as a
// whole word (not inside a longer identifier or path).
absl::Status WithServerFlagNames(const absl::Status& status);

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_SERVER_FLAG_NAMES_H_
