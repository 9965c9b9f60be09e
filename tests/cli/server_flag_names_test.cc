// objmem-server names the lower rooms' option fields as its flags, each
// mapping made where its flag is defined.
#include "cli/server_flag_names.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace objmem::cli {
namespace {

TEST(ServerFlagNamesTest, FieldsBecomeFlags) {
  CLI::App app;
  std::string text;
  bool on = false;
  ServerFlagNames names;
  for (const auto& [field, flag] :
       std::vector<std::pair<std::string, std::string>>{
           {"tls.cert", "--tls-cert"},
           {"tls.key", "--tls-key"},
           {"tls.client_ca", "--tls-client-ca"},
           {"storage.database", "--database"},
           {"storage.max_bytes", "--max-database-mb"},
           {"http_listen", "--http-listen"},
           {"from_data_dir", "--from-data-dir"}}) {
    CLI::Option* defined = names.Field(field, app.add_option(flag, text));
    EXPECT_EQ(defined->get_name(), flag);
  }
  names.Field("redescribe", app.add_flag("--redescribe", on));
  // A field named again (a subcommand's flag) keeps its first flag.
  CLI::App sub;
  names.Field("storage.database", sub.add_option("--db", text));
  const std::pair<std::string, std::string> cases[] = {
      {"tls.cert and tls.key go together: give both or neither",
       "--tls-cert and --tls-key go together: give both or neither"},
      {"tls.client_ca needs tls.cert and tls.key",
       "--tls-client-ca needs --tls-cert and --tls-key"},
      {"storage.database: the URI names port 'x'",
       "--database: the URI names port 'x'"},
      {"storage.max_bytes is a quota on SQLite's files",
       "--max-database-mb is a quota on SQLite's files"},
      {"http_listen: :x is not HOST:PORT",
       "--http-listen: :x is not HOST:PORT"},
      {"or set redescribe to describe", "or set --redescribe to describe"},
      {"from_data_dir /d holds no objmem.db",
       "--from-data-dir /d holds no objmem.db"},
      // A field at a sentence's end, before its full stop.
      {"give tls.key.", "give --tls-key."},
      // Only whole names: not inside a longer identifier or path.
      {"the tls.certificate and my_redescribe stay",
       "the tls.certificate and my_redescribe stay"},
      {"cannot listen on 127.0.0.1:1", "cannot listen on 127.0.0.1:1"},
  };
  for (const auto& [field, flag] : cases) {
    const absl::Status named = names.Apply(absl::InvalidArgumentError(field));
    EXPECT_EQ(named.message(), flag);
    EXPECT_EQ(named.code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_TRUE(names.Apply(absl::OkStatus()).ok());
}

}  // namespace
}  // namespace objmem::cli
