// coopnav dds-check: create and delete one participant with each DDS vendor,
// using the loopback configuration (or --dds-config).
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "commands.hpp"
#include "coopnav/bus/vendor.hpp"

namespace coopnav::cli {

void add_dds_check_command(CLI::App& app, Registry& registry) {
  struct Options {
    int domain = 0;
    std::string config;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("dds-check", "check that both DDS vendors start a participant");
  cmd->add_option("--domain", opt->domain, "DDS domain id")->check(CLI::Range(0, 232));
  cmd->add_option("--dds-config", opt->config, "vendor configuration file (default: loopback only)");
  cmd->callback([opt, &registry] {
    registry.action = [opt] {
      int failures = 0;
      for (bus::Vendor v : {bus::Vendor::cyclone, bus::Vendor::fastdds}) {
        try {
          const std::string reason =
              bus::probe_participant(v, opt->domain, bus::load_config_xml(v, opt->config));
          std::printf("dds-check: %-8s domain %d: %s\n", std::string(bus::to_string(v)).c_str(), opt->domain,
                      reason.empty() ? "participant created and deleted" : reason.c_str());
          failures += reason.empty() ? 0 : 1;
        } catch (const std::exception& e) {
          std::printf("dds-check: %-8s: %s\n", std::string(bus::to_string(v)).c_str(), e.what());
          ++failures;
        }
      }
      return failures == 0 ? 0 : 1;
    };
  });
}

}  // namespace coopnav::cli
