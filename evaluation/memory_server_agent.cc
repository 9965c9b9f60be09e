#include "evaluation/memory_server_agent.h"

namespace objmem {

MemoryServerAgent::MemoryServerAgent(client::MemoryClient& client,
                                     const std::vector<PointCloud>& clouds)
    : client_(client), clouds_(clouds) {}

absl::Status MemoryServerAgent::Reset() {
  absl::StatusOr<v1::ListCategoriesResponse> categories =
      client_.ListCategories();
  if (!categories.ok()) return categories.status();
  for (const v1::Category& category : categories->categories()) {
    absl::StatusOr<int64_t> forgotten = client_.ForgetCategory(category.name());
    if (!forgotten.ok()) return forgotten.status();
  }
  return absl::OkStatus();
}

absl::Status MemoryServerAgent::Teach(const std::string& label, size_t view) {
  return client_.Teach(label, clouds_.at(view)).status();
}

absl::StatusOr<std::string> MemoryServerAgent::Ask(size_t view) {
  absl::StatusOr<v1::RecognizeResponse> response =
      client_.Recognize(clouds_.at(view), 1);
  if (!response.ok()) return response.status();
  last_view_ = view;
  last_recognition_id_ = response->recognition_id();
  return response->known() ? response->label() : std::string();
}

absl::Status MemoryServerAgent::Correct(const std::string& label, size_t view) {
  if (view == last_view_ && !last_recognition_id_.empty()) {
    absl::StatusOr<int64_t> id =
        client_.CorrectById(label, last_recognition_id_);
    if (id.ok() || id.status().code() != absl::StatusCode::kNotFound) {
      return id.status();
    }
  }
  return client_.CorrectWithCloud(label, clouds_.at(view)).status();
}

}  // namespace objmem
