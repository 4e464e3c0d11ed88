// bench_plain_echo --dds cyclone|fastdds --domain D: the plain vendor echo of
// bench_bus. Like `bus_probe echo`, the listener queues every sample and the main
// thread republishes those from vehicle "ping" as vehicle "echo" (stamp kept).
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "plain_pingpong.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Sample {
  std::string vehicle;
  std::uint64_t seq;
  std::int64_t stamp_ns;
  std::vector<std::uint8_t> payload;
};

struct Queue {
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<Sample> samples;
};

void on_sample(void* context, std::string_view vehicle, std::uint64_t seq, std::int64_t stamp_ns,
               const std::uint8_t* payload, std::size_t size) {
  auto* q = static_cast<Queue*>(context);
  {
    std::lock_guard lock(q->mutex);
    q->samples.push_back(
        Sample{std::string(vehicle), seq, stamp_ns, std::vector<std::uint8_t>(payload, payload + size)});
  }
  q->ready.notify_all();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace coopnav;
  std::string dds = "cyclone";
  int domain = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--dds")
      dds = argv[i + 1];
    else if (k == "--domain")
      domain = std::stoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_plain_echo --dds cyclone|fastdds --domain D\n");
      return 2;
    }
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    const bus::Vendor vendor = bus::parse_vendor(dds);
    Queue queue;
    auto endpoint = bench::make_plain_endpoint(vendor, domain, std::string(bus::loopback_config_xml(vendor)),
                                               bus::find_topic(bus::topic::nav_state), &on_sample, &queue);
    std::printf("READY\n");
    std::fflush(stdout);
    const std::string me = "echo";
    std::uint64_t seq = 0;
    std::deque<Sample> batch;
    while (g_stop == 0) {
      {
        std::unique_lock lock(queue.mutex);
        if (!queue.ready.wait_for(lock, std::chrono::milliseconds(20),
                                  [&] { return !queue.samples.empty(); }))
          continue;
        batch.swap(queue.samples);
      }
      for (const Sample& s : batch) {
        if (s.vehicle == "ping")
          (void)endpoint->write(me, ++seq, s.stamp_ns, s.payload.data(), s.payload.size());
      }
      batch.clear();
    }
    std::printf("DONE\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_plain_echo: %s\n", e.what());
    return 2;
  }
}
