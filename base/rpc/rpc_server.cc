#include "base/rpc/rpc_server.h"

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/server_builder.h"
#include "grpcpp/support/byte_buffer.h"

namespace uavfarm::rpc {
namespace {

std::chrono::system_clock::time_point After(absl::Duration d) {
  return std::chrono::system_clock::now() + absl::ToChronoMilliseconds(d);
}

std::string WithPort(const std::string& listen, int port) {
  return absl::StrCat(listen.substr(0, listen.rfind(':')), ":", port);
}

// The few protobuf wire-format pieces the health and reflection clients need; both protocols
// are fixed by gRPC, and their generated code is not part of Debian's grpc++ packages.
void PutVarint(uint64_t v, std::string* out) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}

void PutString(int field, const std::string& s, std::string* out) {
  PutVarint(static_cast<uint64_t>(field) << 3 | 2, out);
  PutVarint(s.size(), out);
  out->append(s);
}

// Walks the top-level fields of one message; calls `on` with (field, wire type, varint value,
// length-delimited bytes). False on malformed input.
template <typename F>
bool ForEachField(absl::string_view in, F on) {
  size_t i = 0;
  auto varint = [&](uint64_t* v) {
    *v = 0;
    for (int shift = 0; shift < 64 && i < in.size(); shift += 7) {
      const uint8_t b = static_cast<uint8_t>(in[i++]);
      *v |= static_cast<uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return true;
    }
    return false;
  };
  while (i < in.size()) {
    uint64_t key = 0, value = 0;
    if (!varint(&key)) return false;
    const int type = static_cast<int>(key & 7);
    absl::string_view bytes;
    if (type == 0) {
      if (!varint(&value)) return false;
    } else if (type == 2) {
      if (!varint(&value) || value > in.size() - i) return false;
      bytes = in.substr(i, value);
      i += value;
    } else if (type == 5) {
      i += 4;
    } else if (type == 1) {
      i += 8;
    } else {
      return false;
    }
    if (i > in.size()) return false;
    on(static_cast<int>(key >> 3), type, value, bytes);
  }
  return true;
}

grpc::ByteBuffer ToBuffer(const std::string& bytes) {
  grpc::Slice slice(bytes);
  return grpc::ByteBuffer(&slice, 1);
}

std::string FromBuffer(const grpc::ByteBuffer& buffer) {
  std::vector<grpc::Slice> slices;
  std::string out;
  if (!buffer.Dump(&slices).ok()) return out;
  for (const grpc::Slice& s : slices) out.append(reinterpret_cast<const char*>(s.begin()), s.size());
  return out;
}

}  // namespace

void EnableHealthAndReflection() {
  static const bool done = [] {
    grpc::EnableDefaultHealthCheckService(true);
    grpc::reflection::InitProtoReflectionServerBuilderPlugin();
    return true;
  }();
  (void)done;
}

std::shared_ptr<grpc::Channel> RpcServer::InProcessChannel() const {
  return server_->InProcessChannel(grpc::ChannelArguments());
}

absl::StatusOr<std::unique_ptr<RpcServer>> RpcServer::Start(
    const RpcServerOptions& options, const std::vector<grpc::Service*>& services) {
  EnableHealthAndReflection();
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      MakeServerCredentials(options.security);
  if (!credentials.ok()) return credentials.status();
  std::unique_ptr<RpcServer> server(new RpcServer);
  server->health_names_ = options.health_names;

  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, *credentials, &port);
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  // With the default of two idle pollers a burst of requests made the server create and end
  // a thread for almost every request.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, 16);
  for (grpc::Service* service : services) builder.RegisterService(service);
  server->server_ = builder.BuildAndStart();
  if (!server->server_ || port == 0) {
    return absl::UnavailableError(absl::StrCat("cannot listen on ", options.listen));
  }
  server->address_ = WithPort(options.listen, port);

  if (!options.health_listen.empty()) {
    grpc::ServerBuilder health;
    int health_port = 0;
    health.AddListeningPort(options.health_listen, grpc::InsecureServerCredentials(), &health_port);
    server->health_server_ = health.BuildAndStart();
    if (!server->health_server_ || health_port == 0) {
      return absl::UnavailableError(
          absl::StrCat("health port: cannot listen on ", options.health_listen));
    }
    server->health_address_ = WithPort(options.health_listen, health_port);
  }
  server->SetServing(true);
  return server;
}

void RpcServer::SetServing(bool serving) {
  for (grpc::Server* s : {server_.get(), health_server_.get()}) {
    if (s == nullptr || s->GetHealthCheckService() == nullptr) continue;
    s->GetHealthCheckService()->SetServingStatus(serving);
    for (const std::string& name : health_names_) {
      s->GetHealthCheckService()->SetServingStatus(name, serving);
    }
  }
}

void RpcServer::Shutdown(absl::Duration grace) {
  if (shut_down_) return;
  shut_down_ = true;
  SetServing(false);
  if (server_) {  // Null only when Start() failed to listen.
    server_->Shutdown(After(std::max(absl::ZeroDuration(), grace)));
    server_->Wait();
  }
  if (health_server_) {
    health_server_->Shutdown(After(absl::ZeroDuration()));
    health_server_->Wait();
  }
}

RpcServer::~RpcServer() { Shutdown(absl::ZeroDuration()); }

const char* HealthStateName(HealthState state) {
  switch (state) {
    case HealthState::kServing: return "SERVING";
    case HealthState::kNotServing: return "NOT_SERVING";
    case HealthState::kUnknownService: return "SERVICE_UNKNOWN";
    case HealthState::kUnreachable: return "UNREACHABLE";
  }
  return "?";
}

HealthState CheckHealth(const std::shared_ptr<grpc::Channel>& channel, const std::string& service,
                        absl::Duration timeout, std::string* detail) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(After(timeout));
  std::string request;
  if (!service.empty()) PutString(1, service, &request);
  const grpc::ByteBuffer request_buffer = ToBuffer(request);
  grpc::ByteBuffer response;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  grpc::Status status;
  stub.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request_buffer,
                 &response, [&](grpc::Status s) {
                   std::lock_guard<std::mutex> lock(mu);
                   status = std::move(s);
                   done = true;
                   cv.notify_all();
                 });
  std::unique_lock<std::mutex> lock(mu);
  cv.wait(lock, [&] { return done; });
  if (status.error_code() == grpc::StatusCode::NOT_FOUND) return HealthState::kUnknownService;
  if (!status.ok()) {
    if (detail != nullptr) {
      *detail = absl::StrCat("code ", status.error_code(), ": ", status.error_message());
    }
    return HealthState::kUnreachable;
  }
  uint64_t serving = 0;
  ForEachField(FromBuffer(response), [&](int field, int type, uint64_t v, absl::string_view) {
    if (field == 1 && type == 0) serving = v;
  });
  // grpc.health.v1.HealthCheckResponse.ServingStatus: 1 SERVING, 2 NOT_SERVING, 3 UNKNOWN.
  if (serving == 1) return HealthState::kServing;
  if (serving == 3) return HealthState::kUnknownService;
  return HealthState::kNotServing;
}

std::vector<std::string> ListServicesByReflection(const std::shared_ptr<grpc::Channel>& channel,
                                                  absl::Duration timeout, std::string* detail) {
  std::vector<std::string> names;
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(After(timeout));
  grpc::CompletionQueue cq;
  auto call = stub.PrepareCall(
      &context, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  auto step = [&cq](void* tag) {
    void* got = nullptr;
    bool ok = false;
    return cq.Next(&got, &ok) && got == tag && ok;
  };
  // ServerReflectionRequest { string list_services = 7; }
  std::string request;
  PutString(7, "", &request);
  grpc::ByteBuffer response;
  grpc::Status status;
  int tags[5];
  call->StartCall(&tags[0]);
  bool ok = step(&tags[0]);
  if (ok) {
    call->Write(ToBuffer(request), &tags[1]);
    ok = step(&tags[1]);
  }
  if (ok) {
    call->WritesDone(&tags[2]);
    ok = step(&tags[2]);
  }
  if (ok) {
    call->Read(&response, &tags[3]);
    ok = step(&tags[3]);
  }
  call->Finish(&status, &tags[4]);
  step(&tags[4]);
  cq.Shutdown();
  void* ignored_tag;
  bool ignored_ok;
  while (cq.Next(&ignored_tag, &ignored_ok)) {
  }
  if (!ok || !status.ok()) {
    if (detail != nullptr) {
      *detail = absl::StrCat("reflection failed: code ", status.error_code(), ": ",
                             status.error_message());
    }
    return names;
  }
  // ServerReflectionResponse { ListServiceResponse list_services_response = 6; }
  // ListServiceResponse { repeated ServiceResponse service = 1; } ServiceResponse { name = 1; }
  ForEachField(FromBuffer(response), [&](int field, int type, uint64_t, absl::string_view list) {
    if (field != 6 || type != 2) return;
    ForEachField(list, [&](int f, int t, uint64_t, absl::string_view service) {
      if (f != 1 || t != 2) return;
      ForEachField(service, [&](int nf, int nt, uint64_t, absl::string_view name) {
        if (nf == 1 && nt == 2) names.emplace_back(name);
      });
    });
  });
  return names;
}

}  // namespace uavfarm::rpc
