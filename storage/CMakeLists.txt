# Durable storage of a perceptual memory in SQLite. Depends on recognition
# types only; sqlite3.h stays in .cc files. Tokens are hashed with OpenSSL's
# SHA-256 (libssl-dev, which gRPC needs anyway).
add_library(objmem_storage
  memory_store.cc
  sqlite_database.cc
  token_store.cc
)
target_include_directories(objmem_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(objmem_storage
  PUBLIC objmem_recognition absl::status absl::statusor
  PRIVATE SQLite::SQLite3 OpenSSL::Crypto absl::strings)
