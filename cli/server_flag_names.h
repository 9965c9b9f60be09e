#ifndef OBJMEM_CLI_SERVER_FLAG_NAMES_H_
#define OBJMEM_CLI_SERVER_FLAG_NAMES_H_

// objmem-server's one mapping from option fields to flags, for messages:
// the rooms below cli name the fields they check (ServerOptions' paths:
// "tls.cert", "storage.database", "http_listen", ...); objmem-server says
// them as the flags a person typed. Each flag that sets such a field names
// it where the flag is defined (Field), so the mapping is the flags' own
// and cannot spell a flag again.

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"

namespace objmem::cli {

// Not thread-safe; filled while the flags are defined, read after parsing.
class ServerFlagNames {
 public:
  // `flag`, just defined, sets the option field `field` ("tls.cert");
  // returns it, to chain its settings. A field named twice (the same flag
  // of two subcommands) keeps its first flag.
  CLI::Option* Field(std::string field, CLI::Option* flag);

  // `status` with every field name in its message replaced by its flag's
  // name ("tls.cert and tls.key go together" -> "--tls-cert and --tls-key
  // go together"); its code and payloads unchanged. A name counts only as
  // a whole word (not inside a longer identifier or path).
  absl::Status Apply(const absl::Status& status) const;

 private:
  std::vector<std::pair<std::string, std::string>> fields_;  // field, flag
};

}  // namespace objmem::cli

#endif  // OBJMEM_CLI_SERVER_FLAG_NAMES_H_
