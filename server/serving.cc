#include "server/serving.h"

#include <fcntl.h>
#include <sys/file.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "proto/convert/json_message.h"
#include "server/service_log.h"

namespace conelab::server {

StatusOr<std::string> ReadPem(const std::string& path, const std::string& field) {
  StatusOr<std::string> text = ReadTextFile(path);
  if (!text.ok()) return InvalidArgument(field + ": " + text.status().message());
  if (text->find("-----BEGIN ") == std::string::npos) {
    return InvalidArgument(field + ": '" + path + "' is not a PEM file");
  }
  return text;
}

StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials(bool plaintext,
                                                                     const v1::TlsConfig& tls) {
  if (plaintext) return grpc::InsecureServerCredentials();
  StatusOr<std::string> cert = ReadPem(tls.cert_file(), "tls.cert_file");
  if (!cert.ok()) return cert.status();
  StatusOr<std::string> key = ReadPem(tls.key_file(), "tls.key_file");
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back({*key, *cert});
  if (!tls.client_ca_file().empty()) {
    StatusOr<std::string> ca = ReadPem(tls.client_ca_file(), "tls.client_ca_file");
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = *ca;
    options.client_certificate_request =
        GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(options);
}

std::unique_ptr<grpc::Server> BuildServer(const std::string& listen, const v1::ServerLimits& limits,
                                          const std::shared_ptr<grpc::ServerCredentials>& credentials,
                                          const std::vector<grpc::Service*>& services, int* port) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.SetMaxReceiveMessageSize(4 << 20);
  // Keepalive: ping idle connections, drop the dead ones; accept the clients' pings (every 10 s
  // at most, also without calls in flight).
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, 1000 * limits.keepalive_time_s());
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 1000 * limits.keepalive_timeout_s());
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 10000);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, 0);
  builder.AddListeningPort(listen, credentials, port);
  for (grpc::Service* service : services) builder.RegisterService(service);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(RefusalLogInterceptor());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  return builder.BuildAndStart();
}

Status LockDatabase(const std::string& db_path, const std::string& program) {
  const std::string lock_path = db_path + "-lock";
  const int fd = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Internal("database lock " + lock_path + ": " + std::strerror(errno));
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    return FailedPrecondition("database " + db_path + " is in use by another " + program + " (" +
                              lock_path + " is locked); give each server its own --db");
  }
  return Status::Ok();  // the descriptor stays open: the lock lasts as long as the process
}

sigset_t BlockStopSignals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

void PrintListening(const std::string& listen, int port) {
  const std::string host = listen.substr(0, listen.rfind(':'));
  std::printf("listening on %s:%d\n", host.c_str(), port);
  std::fflush(stdout);
}

}  // namespace conelab::server
