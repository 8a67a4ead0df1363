// conelab-rigd — the rig server: gRPC API for test campaigns, live DDS streams, SQLite results.
//
//   conelab-rigd [--config FILE] [--listen ADDR] [--db PATH] [--rig-id ID] [--dds-domain N]
//                [--dds-config FILE] [--geometry FILE] [--device-serial S] [--pacing realtime|fast]
//                [--trace-decimation N] [--raw-imu on|off] [--log-level L] [--plaintext]
//                [--tls-cert FILE --tls-key FILE [--tls-client-ca FILE]]
//
// Flags override the config file (conelab.v1.RigConfig in JSON, deploy/rigd.example.json).
// With --listen 127.0.0.1:0 it picks a free port; it prints "listening on ADDR:PORT" on stdout
// once it serves. SIGTERM or SIGINT stop it cleanly: the running point ramps home, state is
// persisted, DDS entities are deleted. Exit status: 0 after a clean stop, 2 bad configuration,
// 1 a failure to start.
#include <grpcpp/grpcpp.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <string>

#include "conelab/v1/config.pb.h"
#include "core/common/format.h"
#include "core/kinematics/envelope.h"
#include "core/math/units.h"
#include "rig/plan.h"
#include "proto/convert/geometry_convert.h"
#include "proto/convert/json_message.h"
#include "auth/token.h"
#include "server/auth.h"
#include "server/config.h"
#include "server/dds_publisher.h"
#include "server/http_gateway.h"
#include "server/live_feed.h"
#include "server/rig_service.h"
#include "server/crash_journal.h"
#include "server/scheduler.h"
#include "server/service_log.h"
#include "server/serving.h"
#include "rig/twin/twin_rig.h"
#include "server/test_hooks.h"
#include "storage/campaign_store.h"
#include "storage/fault_vfs.h"

#ifndef CONELAB_VERSION
#define CONELAB_VERSION "0.0.0"
#endif

namespace conelab::server {
namespace {

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "conelab-rigd: %s\n", message.c_str());
  return code;
}

const char* kUsage =
    "usage: conelab-rigd [--config FILE] [--listen ADDR] [--db PATH] [--rig-id ID]\n"
    "                    [--dds-domain N] [--dds-config FILE] [--geometry FILE]\n"
    "                    [--device-serial S] [--stages both|hexapod|turntable] [--http ADDR]\n"
    "                    [--pacing realtime|fast] [--trace-decimation N] [--raw-imu on|off]\n"
    "                    [--log-level debug|info|warn|error|off] [--version]\n"
    "  --config FILE          conelab.v1.RigConfig as JSON (flags override it)\n"
    "  --listen ADDR          gRPC address, default 127.0.0.1:50051 (port 0: pick a free one)\n"
    "  --db PATH              SQLite database, default conelab.db\n"
    "  --rig-id ID            globally unique rig id, default rig-HOSTNAME\n"
    "  --dds-domain N         DDS domain id, default 0\n"
    "  --dds-config FILE      Cyclone DDS XML, default the built-in loopback configuration\n"
    "  --geometry FILE        platform geometry (conelab.v1.StewartGeometry JSON)\n"
    "  --device-serial S      serial of the inclinometer mounted, default twin-RIG_ID\n"
    "  --http ADDR            serve the dashboard (pages and /api) on a loopback ADDR (port 0: pick one)\n"
    "  --stages S             the twin's stages: both (default) | hexapod | turntable\n"
    "  --pacing MODE          default pacing of campaigns: realtime (default) or fast\n"
    "  --trace-decimation N   store every Nth servo cycle of the platform traces, default 10\n"
    "  --raw-imu on|off       publish raw accelerometer/gyro samples on conelab_imu (default off)\n"
    "  --log-level L          debug | info (default) | warn | error | off; to stderr, or to the\n"
    "                         journal under systemd (which is also told when the server is ready)\n"
    "  --plaintext            serve without TLS (allowed on a loopback --listen address only)\n"
    "  --tls-cert FILE        PEM server certificate chain (TLS)\n"
    "  --tls-key FILE         PEM private key of the certificate\n"
    "  --tls-client-ca FILE   PEM CA bundle: require client certificates it signed (mutual TLS)\n"
    "Test hooks (not for production):\n"
    "  --storage-fault-file F while F exists, database writes fail (its first word: full | ioerr)\n"
    "  --inject-platform-fault KIND@T  every Stewart run's platform develops the fault T s in:\n"
    "                         leg-offset | read-failure | frozen | corrupt\n"
    "  --inject-crash KIND@T  every Stewart run fails T s in: abort (the process dies) | throw\n"
    "Transport: give TLS (config `tls` or the --tls-* flags) or --plaintext on loopback.\n"
    "Tokens (config `tokens`) are required with TLS; without them every local caller is admin.\n";

// The test hooks' flags (not for production).
struct TestHooks {
  std::string storage_fault_file;
  std::optional<rig::InjectedPlatformFault> platform_fault;
  std::optional<InjectedCrash> crash;
};

// The command line as flag -> value ("help" when asked for it); returns an error message or "".
std::string ParseFlags(int argc, char** argv, std::map<std::string, std::string>* flags_out) {
  std::map<std::string, std::string>& flags = *flags_out;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return "help";
    if (arg == "--version") return "version";
    if (arg.rfind("--", 0) != 0) return "unexpected argument '" + arg + "'";
    if (arg == "--plaintext") {  // the one flag without a value
      flags["plaintext"] = "on";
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
    flags[arg.substr(2)] = value;
  }
  return "";
}

// --NAME's value as a whole number in [lo, hi]; returns an error message or "".
std::string WholeNumberFlag(const std::string& name, const std::string& text, int lo, int hi,
                            int* out) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo || v > hi) {
    return "--" + name + " must be a whole number in [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "], got '" + text + "'";
  }
  *out = static_cast<int>(v);
  return "";
}

// One flag into the config (or the test hooks); returns an error message or "".
std::string ApplyFlag(const std::string& name, const std::string& value, v1::RigConfig* config,
                      TestHooks* hooks) {
  if (name == "listen") {
    config->set_listen(value);
  } else if (name == "db") {
    config->set_db_path(value);
  } else if (name == "rig-id") {
    config->set_rig_id(value);
  } else if (name == "dds-domain") {
    int v = 0;
    if (std::string e = WholeNumberFlag(name, value, 0, 232, &v); !e.empty()) return e;
    config->set_dds_domain(v);
  } else if (name == "dds-config") {
    config->set_dds_config(value);
  } else if (name == "geometry") {
    config->set_geometry_file(value);
  } else if (name == "http") {
    config->set_http_listen(value);
  } else if (name == "device-serial") {
    config->set_device_serial(value);
  } else if (name == "stages") {
    if (value != "both" && value != "hexapod" && value != "turntable") {
      return "--stages must be both, hexapod or turntable, got '" + value + "'";
    }
    config->set_no_turntable(value == "hexapod");
    config->set_no_hexapod(value == "turntable");
  } else if (name == "pacing") {
    if (value == "realtime") {
      config->set_pacing(v1::PACING_REALTIME);
    } else if (value == "fast") {
      config->set_pacing(v1::PACING_FAST);
    } else {
      return "--pacing must be realtime or fast, got '" + value + "'";
    }
  } else if (name == "raw-imu") {
    if (value != "on" && value != "off") return "--raw-imu must be on or off, got '" + value + "'";
    config->set_publish_raw_imu(value == "on");
  } else if (name == "storage-fault-file") {
    hooks->storage_fault_file = value;
  } else if (name == "inject-platform-fault") {
    StatusOr<rig::InjectedPlatformFault> f = rig::ParsePlatformFault(value);
    if (!f.ok()) return "--inject-platform-fault: " + f.status().message();
    hooks->platform_fault = *f;
  } else if (name == "inject-crash") {
    hooks->crash = ParseInjectedCrash(value);
    if (!hooks->crash) return "--inject-crash must be abort@SECONDS or throw@SECONDS, got " + value;
  } else if (name == "plaintext") {
    config->set_plaintext(true);
  } else if (name == "tls-cert") {
    config->mutable_tls()->set_cert_file(value);
  } else if (name == "tls-key") {
    config->mutable_tls()->set_key_file(value);
  } else if (name == "tls-client-ca") {
    config->mutable_tls()->set_client_ca_file(value);
  } else if (name == "trace-decimation") {
    int v = 0;
    if (std::string e = WholeNumberFlag(name, value, 1, 1000, &v); !e.empty()) return e;
    config->set_trace_decimation(v);
  } else {
    return "unknown option --" + name + " (see --help)";
  }
  return "";
}

// Parses the flags into the config (over the --config file's); returns an error message or "".
std::string ApplyFlags(int argc, char** argv, v1::RigConfig* config, std::string* config_file,
                       std::string* log_level, TestHooks* hooks) {
  std::map<std::string, std::string> flags;
  if (std::string e = ParseFlags(argc, argv, &flags); !e.empty()) return e;
  if (flags.count("config")) *config_file = flags["config"];
  if (!config_file->empty()) {
    const Status read = ReadJsonMessageFile(*config_file, config);
    if (!read.ok()) return "--config: " + read.message();
  }
  for (const auto& [name, value] : flags) {
    if (name == "config") continue;
    if (name == "log-level") {
      *log_level = value;
      continue;
    }
    if (std::string e = ApplyFlag(name, value, config, hooks); !e.empty()) return e;
  }
  return "";
}

v1::RigInfo MakeInfo(const v1::RigConfig& config, const rig::RigCapabilities& rig,
                     const v1::StewartGeometry& geometry_message) {
  v1::RigInfo info;
  info.set_rig_id(config.rig_id());
  info.set_version(CONELAB_VERSION);
  *info.mutable_geometry() = geometry_message;
  info.set_backend(rig.kind);
  info.set_device_serial(config.device_serial());
  info.set_traceability(config.traceability());
  info.set_servo_rate_hz(rig.servo_rate_hz);
  info.set_max_frequency_hz(kMaxMotionFrequency_hz);
  for (const rig::EnvelopeSample& e : rig.envelope) {
    v1::EnvelopeSample* s = info.add_envelope();
    s->set_freq_hz(e.frequency_hz);
    s->set_max_cone_angle_deg(RadToDeg(e.max_cone_angle_rad));
    s->set_limiting(std::string(EnvelopeLimitName(e.limiting)));
  }
  for (const std::string& d : rig.device_profiles) info.add_device_profiles(d);
  for (const std::string& p : PresetNames()) info.add_presets(p);
  info.set_has_turntable(rig.has_turntable);
  info.set_no_hexapod(!rig.has_hexapod);
  info.set_default_pacing(config.pacing());
  info.set_max_points_per_campaign(kMaxCampaignPoints);
  *info.mutable_safety() = config.safety();
  return info;
}

// The backend the config names (server/config.cc lists the known ones): where a hardware backend
// is constructed from its driver settings.
StatusOr<std::unique_ptr<rig::Rig>> MakeRig(const v1::RigConfig& config,
                                            const StewartGeometry& geometry, const TestHooks& hooks) {
  if (config.backend() == "twin") {
    rig::TwinOptions twin;
    twin.geometry = geometry;
    twin.servo_rate_hz = config.servo_rate_hz();
    twin.platform_fault = hooks.platform_fault;
    twin.has_hexapod = !config.no_hexapod();
    twin.has_turntable = !config.no_turntable();
    return std::unique_ptr<rig::Rig>(std::make_unique<rig::TwinRig>(twin));
  }
  return InvalidArgument("backend: unknown rig backend " + QuoteForMessage(config.backend()));
}

ServiceLimits ServiceLimitsOf(const v1::ServerLimits& l) {
  ServiceLimits limits;
  limits.max_queued_per_submitter = l.max_queued_per_submitter();
  limits.max_watch_streams = l.max_watch_streams();
  limits.max_watch_backlog = l.max_watch_backlog();
  limits.max_watch_streams_per_caller = l.max_watch_streams_per_caller();
  limits.watch_write_timeout_s = l.watch_write_timeout_s();
  limits.max_page_bytes = l.max_page_bytes();
  return limits;
}

SchedulerOptions SchedulerOptionsOf(const v1::RigConfig& config) {
  SchedulerOptions options;
  options.rig_id = config.rig_id();
  options.device_serial = config.device_serial();
  options.default_pacing = config.pacing();
  options.trace_decimation = config.trace_decimation();
  options.publish_raw_imu = config.publish_raw_imu();
  options.realtime_priority = std::max(0, config.realtime_priority());
  options.bounds.servo_rate_hz = config.servo_rate_hz();
  options.bounds.max_tracking_error_m = config.safety().max_tracking_error_m();
  options.bounds.stroke_margin_m = config.safety().stroke_margin_m();
  options.bounds.max_point_duration_s = config.safety().max_point_duration_s();
  options.bounds.max_campaign_motion_s = config.safety().max_campaign_motion_s();
  // Which campaign was running if this process dies of a fatal error (crash-loop quarantine).
  options.crash_journal = config.db_path() + "-crashes";
  return options;
}

// The store, locked to this process: one server per database (a second one would take the first
// one's running campaign and run it again). The lock is the kernel's (flock on DB-lock): it goes
// with the process, kill -9 included. The storage-fault test hook wraps it in a failing VFS.
StatusOr<std::unique_ptr<storage::CampaignStore>> OpenStore(const std::string& db_path,
                                                           const TestHooks& hooks) {
  std::string vfs;
  if (!hooks.storage_fault_file.empty()) {
    CONELAB_RETURN_IF_ERROR(storage::RegisterFaultVfs(hooks.storage_fault_file));
    vfs = storage::kFaultVfsName;
    spdlog::warn("test hook: storage faults while {} exists", hooks.storage_fault_file);
  }
  CONELAB_RETURN_IF_ERROR(LockDatabase(db_path, "conelab-rigd"));
  StatusOr<std::unique_ptr<storage::CampaignStore>> store = storage::CampaignStore::Open(db_path, vfs);
  if (!store.ok()) return Status(store.status().code(), "database " + db_path + ": " + store.status().message());
  return store;
}

// One line of what the server runs with, for the operator (names of tokens, never a token).
void LogStartup(const v1::RigConfig& config, const std::string& config_file,
                const rig::RigCapabilities& rig, int port) {
  std::string tokens;
  for (const v1::TokenEntry& t : config.tokens()) {
    tokens += (tokens.empty() ? "" : ", ") + t.name() + " (" + std::string(auth::RoleName(t.role())) + ")";
  }
  const std::string host = config.listen().substr(0, config.listen().rfind(':'));
  spdlog::info("conelab-rigd {} rig {} ({} backend, {:g} Hz servo, device serial {}) on {}:{} "
               "({}), db {}, dds domain {}{}{}, pacing {}, config {}, tokens [{}]",
               CONELAB_VERSION, config.rig_id(), rig.kind, rig.servo_rate_hz, config.device_serial(),
               host, port, config.plaintext() ? "plaintext" : (config.tls().client_ca_file().empty() ? "tls" : "mutual tls"),
               config.db_path(), config.dds_domain(),
               config.dds_config().empty() ? "" : " (" + config.dds_config() + ")",
               config.dds().ros2_names() ? " with ROS 2 names (rt/conelab/...)" : "",
               config.pacing() == v1::PACING_FAST ? "fast" : "realtime",
               config_file.empty() ? "none" : config_file, tokens);
}

int Run(int argc, char** argv) {
  // SIGTERM/SIGINT are taken by sigwait below: blocked before any thread exists.
  const sigset_t signals = BlockStopSignals();
  v1::RigConfig config;
  std::string config_file;
  TestHooks hooks;
  std::string log_level = "info";
  const std::string flag_error = ApplyFlags(argc, argv, &config, &config_file, &log_level, &hooks);
  if (flag_error == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (flag_error == "version") {
    std::printf("%s %s\n", "conelab-rigd", CONELAB_VERSION);
    return 0;
  }
  if (!flag_error.empty()) return Fail(2, flag_error);
  if (const Status s = InitServiceLog("conelab-rigd", log_level); !s.ok()) return Fail(2, s.message());
  char host_name[256] = "localhost";
  gethostname(host_name, sizeof host_name - 1);
  if (const Status s = ResolveConfig(&config, host_name); !s.ok()) return Fail(2, s.message());
  StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      ServerCredentials(config.plaintext(), config.tls());
  if (!credentials.ok()) return Fail(2, credentials.status().message());
  if (config.tokens_size() == 0) {
    spdlog::warn("no tokens configured: every local caller is admin (development mode)");
  }
  StewartGeometry geometry = DefaultGeometry();
  if (!config.geometry_file().empty()) {
    StatusOr<StewartGeometry> g = LoadGeometryFile(config.geometry_file());
    if (!g.ok()) return Fail(2, "geometry: " + g.status().message());
    geometry = *g;
  }
  std::string dds_config;
  if (!config.dds_config().empty()) dds_config = "file://" + config.dds_config();

  StatusOr<std::unique_ptr<storage::CampaignStore>> store = OpenStore(config.db_path(), hooks);
  if (!store.ok()) return Fail(1, store.status().message());
  const dds::Naming naming = config.dds().ros2_names() ? dds::Naming::kRos2 : dds::Naming::kConelab;
  StatusOr<std::unique_ptr<DdsPublisher>> dds = DdsPublisher::Create(
      static_cast<uint32_t>(config.dds_domain()), dds_config, config.rig_id(), naming);
  if (!dds.ok()) return Fail(1, dds.status().message());

  // The rig backend (config `backend`), wrapped in the test hooks.
  StatusOr<std::unique_ptr<rig::Rig>> backend = MakeRig(config, geometry, hooks);
  if (!backend.ok()) return Fail(2, backend.status().message());
  rig::Rig* rig = backend->get();
  std::optional<CrashingRig> crashing;
  if (hooks.crash) rig = &crashing.emplace(rig, *hooks.crash);

  const SchedulerOptions options = SchedulerOptionsOf(config);
  if (const Status s = InstallCrashJournal(options.crash_journal); !s.ok()) return Fail(1, s.message());
  Scheduler scheduler(options, rig, store->get(), dds->get());
  RigServiceImpl service(&scheduler, store->get(),
                         MakeInfo(config, rig->Capabilities(), GeometryToProto(geometry, "platform")),
                         Authorizer({config.tokens().begin(), config.tokens().end()}),
                         ServiceLimitsOf(config.limits()), dds->get());
  int port = 0;
  std::unique_ptr<grpc::Server> server =
      BuildServer(config.listen(), config.limits(), *credentials, {&service}, &port);
  if (server == nullptr || port == 0) return Fail(1, "cannot listen on " + config.listen());
  if (const Status s = scheduler.Start(); !s.ok()) return Fail(1, s.message());

  PrintListening(config.listen(), port);
  LogStartup(config, config_file, rig->Capabilities(), port);
  // The dashboard calls the service through the server's in-process channel: the same checks
  // of the same tokens and roles as any gRPC caller.
  std::unique_ptr<LiveFeed> live;
  std::unique_ptr<HttpGateway> http;
  if (!config.http_listen().empty()) {
    // The live view reads the rig's own DDS streams, as any subscriber on its domain does.
    StatusOr<std::unique_ptr<LiveFeed>> feed = LiveFeed::Create(static_cast<uint32_t>(config.dds_domain()), dds_config, naming);
    if (!feed.ok()) return Fail(1, "live view: " + feed.status().message());
    live = *std::move(feed);
    HttpGateway::Options http_options;
    http_options.db_path = config.db_path();
    http_options.live = live.get();
    http_options.live_rig_id = config.rig_id();
    if (!config.plaintext()) http_options.tls = &config.tls();
    StatusOr<std::unique_ptr<HttpGateway>> gateway =
        HttpGateway::Start(config.http_listen(), server->InProcessChannel(grpc::ChannelArguments()), http_options);
    if (!gateway.ok()) return Fail(2, gateway.status().message());
    http = *std::move(gateway);
    const std::string http_line = http->ListeningLine(config.http_listen());
    std::printf("%s\n", http_line.c_str());
    std::fflush(stdout);
    spdlog::info("dashboard: {}", http_line);
  }
  NotifyReady("serving rig " + config.rig_id() + " on port " + std::to_string(port));

  int signal_number = 0;
  sigwait(&signals, &signal_number);
  spdlog::info("{}: stopping", strsignal(signal_number));
  NotifyStopping();
  http.reset();
  service.Shutdown();
  scheduler.Stop();  // ramps the running point home, persists its state
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  server->Wait();
  spdlog::info("stopped");
  return 0;
}

}  // namespace
}  // namespace conelab::server

int main(int argc, char** argv) { return conelab::server::Run(argc, argv); }
