#include "cli/server_flag_names.h"

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>

#include "absl/strings/cord.h"
namespace objmem::cli {
namespace {

bool IsNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' ||
         c == '-';
}

}  // namespace

CLI::Option* ServerFlagNames::Field(std::string field, CLI::Option* flag) {
  for (const auto& [known, name] : fields_) {
    if (known == field) return flag;
  }
  fields_.emplace_back(std::move(field), flag->get_name());
  // Longer names first where one starts another (tls.client_ca before
  // tls.c...), so that a name is replaced whole.
  std::stable_sort(fields_.begin(), fields_.end(),
                   [](const auto& a, const auto& b) {
                     return a.first.size() > b.first.size();
                   });
  return flag;
}

absl::Status ServerFlagNames::Apply(const absl::Status& status) const {
  if (status.ok()) return status;
  const std::string_view message(status.message().data(),
                                 status.message().size());
  std::string named;
  size_t i = 0;
  while (i < message.size()) {
    bool replaced = false;
    if (i == 0 || !IsNameChar(message[i - 1])) {
      for (const auto& [field, flag] : fields_) {
        const size_t end = i + field.size();
        // A trailing '.' ends a sentence, not a path.
        if (message.substr(i, field.size()) == field &&
            (end == message.size() || !IsNameChar(message[end]) ||
             (message[end] == '.' &&
              (end + 1 == message.size() || !IsNameChar(message[end + 1]))))) {
          named.append(flag);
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
