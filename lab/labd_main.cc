// conelab-labd — the lab server: one queue over many conelab-rigd servers, admission by each
// rig's physics, dispatch, failover, and the lab's results in one SQLite file.
//
//   conelab-labd [--config FILE] [--listen ADDR] [--db PATH] [--rig ID=HOST:PORT]...
//                [--poll-interval S] [--rig-timeout S] [--dds-domain N] [--dds-config FILE]
//                [--no-heartbeats] [--http ADDR] [--log-level L] [--plaintext]
//                [--tls-cert FILE --tls-key FILE [--tls-client-ca FILE]]
//
// Flags override the config file (conelab.v1.LabConfig in JSON, deploy/labd.example.json);
// --rig adds a rig to the config's list. With --listen 127.0.0.1:0 it picks a free port and
// prints "listening on ADDR:PORT" once it serves. SIGTERM or SIGINT stop it cleanly. Exit
// status: 0 after a clean stop, 2 bad configuration, 1 a failure to start.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>

#include <spdlog/spdlog.h>

#include "conelab/v1/config.pb.h"
#include "lab/lab.h"
#include "lab/lab_config.h"
#include "lab/lab_service.h"
#include "lab/lab_store.h"
#include "proto/convert/json_message.h"
#include "auth/token.h"
#include "server/auth.h"
#include "server/http_gateway.h"
#include "server/live_feed.h"
#include "server/service_log.h"
#include "server/serving.h"

#ifndef CONELAB_VERSION
#define CONELAB_VERSION "0.0.0"
#endif

namespace conelab::lab {
namespace {

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "conelab-labd: %s\n", message.c_str());
  return code;
}

const char* kUsage =
    "usage: conelab-labd [--config FILE] [--listen ADDR] [--db PATH] [--rig ID=HOST:PORT]...\n"
    "  --config FILE          conelab.v1.LabConfig as JSON (flags override it)\n"
    "  --listen ADDR          gRPC address, default 127.0.0.1:50061 (port 0: pick a free one)\n"
    "  --db PATH              SQLite database, default conelab-lab.db\n"
    "  --rig ID=HOST:PORT     a rig server (repeatable; added to the config's rigs)\n"
    "  --poll-interval S      how often each rig is asked for its state, default 0.5 s\n"
    "  --rig-timeout S        a rig silent this long (gRPC and heartbeat) is unreachable, default 10 s\n"
    "  --dds-domain N         DDS domain of the rigs' heartbeats, default 0\n"
    "  --dds-config FILE      Cyclone DDS XML, default the built-in loopback configuration\n"
    "  --no-heartbeats        follow the rigs by gRPC polls alone\n"
    "  --http ADDR            serve the dashboard (pages and /api) on a loopback ADDR (port 0: pick one)\n"
    "  --log-level L          debug | info (default) | warn | error | off; to stderr, or to the\n"
    "                         journal under systemd (which is also told when the server is ready)\n"
    "  --version              print conelab-labd VERSION\n"
    "  --plaintext            serve without TLS (allowed on a loopback --listen address only)\n"
    "  --tls-cert FILE        PEM server certificate chain (TLS)\n"
    "  --tls-key FILE         PEM private key of the certificate\n"
    "  --tls-client-ca FILE   PEM CA bundle: require client certificates it signed (mutual TLS)\n"
    "Tokens (config `tokens`) are required with TLS; without them every local caller is admin.\n";

std::string ParseSeconds(const std::string& flag, const std::string& text, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') return flag + " must be a number of seconds, got '" + text + "'";
  *out = v;
  return "";
}

// The command line over the config; returns an error message, "help" or "".
std::string ApplyFlags(int argc, char** argv, v1::LabConfig* config, std::string* log_level) {
  std::string config_file;
  std::vector<std::pair<std::string, std::string>> flags;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return "help";
    if (arg == "--version") return "version";
    if (arg.rfind("--", 0) != 0) return "unexpected argument '" + arg + "'";
    static const std::set<std::string> kValued = {"--config", "--listen", "--db", "--rig", "--poll-interval",
                                                  "--rig-timeout", "--dds-domain", "--dds-config",
                                                  "--tls-cert", "--tls-key", "--tls-client-ca", "--http",
                                                  "--log-level"};
    const std::string name = arg.substr(0, arg.find('='));
    if (name != "--plaintext" && name != "--no-heartbeats" && kValued.count(name) == 0) {
      return "unknown option " + name + " (see --help)";
    }
    if (arg == "--plaintext" || arg == "--no-heartbeats") {
      flags.emplace_back(arg.substr(2), "on");
      continue;
    }
    std::string value;
    if (const size_t eq = arg.find('='); eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      return arg + " needs a value";
    }
    if (arg == "--config") {
      config_file = value;
    } else if (arg == "--log-level") {
      *log_level = value;
    } else {
      flags.emplace_back(arg.substr(2), value);
    }
  }
  if (!config_file.empty()) {
    const Status read = ReadJsonMessageFile(config_file, config);
    if (!read.ok()) return "--config: " + read.message();
  }
  for (const auto& [name, value] : flags) {
    if (name == "listen") {
      config->set_listen(value);
    } else if (name == "db") {
      config->set_db_path(value);
    } else if (name == "rig") {
      const size_t eq = value.find('=');
      if (eq == std::string::npos || eq == 0) return "--rig must be ID=HOST:PORT, got '" + value + "'";
      v1::LabRigEntry* rig = config->add_rigs();
      rig->set_id(value.substr(0, eq));
      rig->set_endpoint(value.substr(eq + 1));
    } else if (name == "poll-interval") {
      double v = 0.0;
      if (std::string e = ParseSeconds("--poll-interval", value, &v); !e.empty()) return e;
      config->set_poll_interval_s(v);
    } else if (name == "rig-timeout") {
      double v = 0.0;
      if (std::string e = ParseSeconds("--rig-timeout", value, &v); !e.empty()) return e;
      config->set_rig_timeout_s(v);
    } else if (name == "dds-domain") {
      char* end = nullptr;
      const long v = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || v < 0 || v > 232) {
        return "--dds-domain must be a whole number in [0, 232], got '" + value + "'";
      }
      config->set_dds_domain(static_cast<int>(v));
    } else if (name == "dds-config") {
      config->set_dds_config(value);
    } else if (name == "http") {
      config->set_http_listen(value);
    } else if (name == "no-heartbeats") {
      config->set_no_heartbeats(true);
    } else if (name == "plaintext") {
      config->set_plaintext(true);
    } else if (name == "tls-cert") {
      config->mutable_tls()->set_cert_file(value);
    } else if (name == "tls-key") {
      config->mutable_tls()->set_key_file(value);
    } else if (name == "tls-client-ca") {
      config->mutable_tls()->set_client_ca_file(value);
    } else {
      return "unknown option --" + name + " (see --help)";
    }
  }
  return "";
}

// One line of what the lab server runs with (names of tokens, never a token).
void LogStartup(const v1::LabConfig& config, int port) {
  std::string rigs, tokens;
  for (const v1::LabRigEntry& r : config.rigs()) rigs += (rigs.empty() ? "" : ", ") + r.id() + "=" + r.endpoint();
  for (const v1::TokenEntry& t : config.tokens()) {
    tokens += (tokens.empty() ? "" : ", ") + t.name() + " (" + std::string(auth::RoleName(t.role())) + ")";
  }
  const std::string host = config.listen().substr(0, config.listen().rfind(':'));
  spdlog::info("conelab-labd {} on {}:{} ({}), db {}, rigs [{}], poll {:g} s, rig timeout {:g} s, "
               "heartbeats {}{}, tokens [{}]",
               CONELAB_VERSION, host, port,
               config.plaintext() ? "plaintext" : (config.tls().client_ca_file().empty() ? "tls" : "mutual tls"),
               config.db_path(), rigs, config.poll_interval_s(), config.rig_timeout_s(),
               config.no_heartbeats() ? "off" : "dds domain " + std::to_string(config.dds_domain()),
               config.dds().ros2_names() ? " with ROS 2 names" : "", tokens);
}

int Run(int argc, char** argv) {
  // SIGTERM/SIGINT are taken by sigwait below: blocked before any thread exists.
  const sigset_t signals = server::BlockStopSignals();
  v1::LabConfig config;
  std::string log_level = "info";
  const std::string flag_error = ApplyFlags(argc, argv, &config, &log_level);
  if (flag_error == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (flag_error == "version") {
    std::printf("%s %s\n", "conelab-labd", CONELAB_VERSION);
    return 0;
  }
  if (!flag_error.empty()) return Fail(2, flag_error);
  if (const Status s = server::InitServiceLog("conelab-labd", log_level); !s.ok()) return Fail(2, s.message());
  if (const Status s = ResolveLabConfig(&config); !s.ok()) return Fail(2, s.message());
  StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      server::ServerCredentials(config.plaintext(), config.tls());
  if (!credentials.ok()) return Fail(2, credentials.status().message());
  if (config.tokens_size() == 0) {
    spdlog::warn("no tokens configured: every local caller is admin (development mode)");
  }
  if (const Status s = server::LockDatabase(config.db_path(), "conelab-labd"); !s.ok()) return Fail(1, s.message());
  StatusOr<std::unique_ptr<LabStore>> store = LabStore::Open(config.db_path());
  if (!store.ok()) return Fail(1, "database " + config.db_path() + ": " + store.status().message());
  const dds::Naming naming = config.dds().ros2_names() ? dds::Naming::kRos2 : dds::Naming::kConelab;
  std::unique_ptr<HeartbeatMonitor> heartbeats;
  if (!config.no_heartbeats()) {
    StatusOr<std::unique_ptr<HeartbeatMonitor>> monitor = HeartbeatMonitor::Create(
        static_cast<uint32_t>(config.dds_domain()),
        config.dds_config().empty() ? "" : "file://" + config.dds_config(), naming);
    if (!monitor.ok()) return Fail(1, "DDS heartbeats: " + monitor.status().message());
    heartbeats = *std::move(monitor);
  }
  StatusOr<std::unique_ptr<Lab>> lab = Lab::Create(config, store->get(), heartbeats.get());
  if (!lab.ok()) return Fail(2, lab.status().message());
  LabServiceImpl service(lab->get(),
                         server::Authorizer({config.tokens().begin(), config.tokens().end()}));
  int port = 0;
  std::unique_ptr<grpc::Server> grpc_server =
      server::BuildServer(config.listen(), config.limits(), *credentials, {&service}, &port);
  if (grpc_server == nullptr || port == 0) return Fail(1, "cannot listen on " + config.listen());
  if (const Status s = (*lab)->Start(); !s.ok()) return Fail(1, s.message());
  server::PrintListening(config.listen(), port);
  LogStartup(config, port);
  // The dashboard calls the LabService through the in-process channel: gRPC's role checks.
  // Its live view reads the rigs' DDS streams on their domain (unless DDS does not reach labd).
  std::unique_ptr<server::LiveFeed> live;
  std::unique_ptr<server::HttpGateway> http;
  if (!config.http_listen().empty()) {
    if (!config.no_heartbeats()) {
      StatusOr<std::unique_ptr<server::LiveFeed>> feed = server::LiveFeed::Create(
          static_cast<uint32_t>(config.dds_domain()), config.dds_config().empty() ? "" : "file://" + config.dds_config(),
          naming);
      if (!feed.ok()) return Fail(1, "live view: " + feed.status().message());
      live = *std::move(feed);
    }
    server::HttpGateway::Options options;
    options.kind = server::HttpGateway::Kind::kLab;
    options.live = live.get();
    options.db_path = config.db_path();
    if (!config.plaintext()) options.tls = &config.tls();
    StatusOr<std::unique_ptr<server::HttpGateway>> gateway = server::HttpGateway::Start(
        config.http_listen(), grpc_server->InProcessChannel(grpc::ChannelArguments()), options);
    if (!gateway.ok()) return Fail(2, gateway.status().message());
    http = *std::move(gateway);
    const std::string http_line = http->ListeningLine(config.http_listen());
    std::printf("%s\n", http_line.c_str());
    std::fflush(stdout);
    spdlog::info("dashboard: {}", http_line);
  }
  server::NotifyReady("serving " + std::to_string(config.rigs_size()) + " rigs on port " + std::to_string(port));

  int signal_number = 0;
  sigwait(&signals, &signal_number);
  spdlog::info("{}: stopping", strsignal(signal_number));
  server::NotifyStopping();
  http.reset();
  live.reset();
  (*lab)->Stop();
  grpc_server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  grpc_server->Wait();
  spdlog::info("stopped");
  return 0;
}

}  // namespace
}  // namespace conelab::lab

int main(int argc, char** argv) { return conelab::lab::Run(argc, argv); }
