#include <fstream>
#include <stdexcept>

#include "ascento/framework/manifest.hpp"
#include "ascento/launch/launcher.hpp"

namespace ascento::launch {

std::string write_discovery_profiles(const Deployment& d, const std::string& path) {
  if (d.discovery.mode == DiscoveryMode::kMulticast) return "";
  std::string profile;
  if (d.discovery.mode == DiscoveryMode::kInitialPeers) {
    // Unicast discovery only: initial peers plus an explicit metatraffic unicast locator, which
    // keeps Fast DDS from adding its default multicast locators. Several participants per host
    // need a wider peer port range than the default 4.
    std::string peers;
    for (const auto& p : d.discovery.peers) {
      peers += "            <locator><udpv4><address>" + p + "</address></udpv4></locator>\n";
    }
    profile = R"(    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ascento.udp.peers</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ascento.deployment">
      <rtps>
        <name>ascento</name>
        <userTransports><transport_id>ascento.udp.peers</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
)" + peers + R"(          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
)";
  } else {
    const auto colon = d.discovery.server.rfind(':');
    const std::string addr = d.discovery.server.substr(0, colon);
    const std::string port = d.discovery.server.substr(colon + 1);
    // Server id 0's GUID prefix, as `fastdds discovery -i 0` uses.
    profile = R"(    <participant profile_name="ascento.deployment">
      <rtps>
        <name>ascento</name>
        <userTransports><transport_id>ascento.udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>)" +
              addr + "</address><port>" + port + R"(</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
)";
  }
  std::string xml(fw::embedded_qos_profiles());
  const auto end = xml.rfind("</profiles>");
  if (end == std::string::npos)
    throw std::runtime_error("embedded QoS profiles have no </profiles>");
  // A second <transport_descriptors> block is not allowed: merge into the existing one.
  const auto td = profile.find("<transport_descriptors>");
  if (td != std::string::npos) {
    const auto td_end =
        profile.find("</transport_descriptors>") + std::string("</transport_descriptors>\n").size();
    const std::string inner =
        profile.substr(profile.find('\n', td) + 1,
                       profile.find("    </transport_descriptors>") - profile.find('\n', td) - 1);
    profile.erase(td - 4, td_end - (td - 4));
    const auto close = xml.find("</transport_descriptors>");
    xml.insert(close, inner.substr(2) + "    ");
  }
  xml.insert(xml.rfind("</profiles>"), profile + "  ");
  std::ofstream(path) << xml;
  return path;
}

}  // namespace ascento::launch
