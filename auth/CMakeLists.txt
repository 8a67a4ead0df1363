# conelab::auth — bearer tokens (generation, SHA-256, roles, the config's token list): what the
# server checks and the CLI's `token` command makes. No gRPC.
find_package(OpenSSL REQUIRED)
add_library(conelab_auth STATIC token.cc)
add_library(conelab::auth ALIAS conelab_auth)
target_link_libraries(conelab_auth PUBLIC conelab::proto conelab::core
  PRIVATE OpenSSL::Crypto conelab::warnings)
