#include "cli/server_flag_names.h"

#include <cctype>
#include <string>
#include <string_view>

#include "absl/strings/cord.h"
namespace objmem::cli {
namespace {

struct FieldFlag {
  std::string_view field;
  std::string_view flag;
};

// Longer names first where one starts another.
constexpr FieldFlag kFieldFlags[] = {
    {"tls.client_ca", "--tls-client-ca"},
    {"tls.cert", "--tls-cert"},
    {"tls.key", "--tls-key"},
    {"http_allowed_hosts", "--http-allowed-hosts"},
    {"http_cors_origin", "--http-cors-origin"},
    {"http_listen", "--http-listen"},
    {"redescribe", "--redescribe"},
    {"storage.database", "--database"},
    {"storage.data_dir", "--data-dir"},
    {"storage.max_bytes", "--max-database-mb"},
    {"from_data_dir", "--from-data-dir"},
    {"max_points", "--max-points"},
    {"max_message_bytes", "--max-message-bytes"},
};

bool IsNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' ||
         c == '-';
}

}  // namespace

absl::Status WithServerFlagNames(const absl::Status& status) {
  if (status.ok()) return status;
  const std::string_view message(status.message().data(),
                                 status.message().size());
  std::string named;
  size_t i = 0;
  while (i < message.size()) {
    bool replaced = false;
    if (i == 0 || !IsNameChar(message[i - 1])) {
      for (const FieldFlag& entry : kFieldFlags) {
        const size_t end = i + entry.field.size();
        // A trailing '.' ends a sentence, not a path.
        if (message.substr(i, entry.field.size()) == entry.field &&
            (end == message.size() || !IsNameChar(message[end]) ||
             (message[end] == '.' &&
              (end + 1 == message.size() || !IsNameChar(message[end + 1]))))) {
          named.append(entry.flag);
          i = end;
          replaced = true;
          break;
        }
      }
    }
    if (!replaced) named.push_back(message[i++]);
  }
  absl::Status out(status.code(), named);
  status.ForEachPayload([&](absl::string_view url, const absl::Cord& payload) {
    out.SetPayload(url, payload);
  });
  return out;
}

}  // namespace objmem::cli
