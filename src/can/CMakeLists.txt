add_library(ehsteer_can STATIC
  bit_timing.cc
  candump_log.cc
  j1939.cc
  gnss_messages.cc
  guidance_messages.cc
  network_messages.cc
  steering_messages.cc
  valve_messages.cc
  pcap_reader.cc
  pcap_writer.cc
  virtual_bus.cc)
target_link_libraries(ehsteer_can PUBLIC ehsteer_common)

ehsteer_add_tests(can_tests
  SOURCES
    test/bit_timing_test.cc
    test/candump_log_test.cc
    test/j1939_test.cc
    test/messages_test.cc
    test/gnss_range_test.cc
    test/pcap_reader_test.cc
    test/pcap_writer_test.cc
    test/virtual_bus_test.cc
  LIBS ehsteer_can ehsteer_counting_allocator)

# Frame descriptions for `ehsteer can decode` (decode.h).
target_sources(ehsteer_can PRIVATE decode.cc)
target_sources(can_tests PRIVATE test/decode_test.cc)

# Address claiming and the real transports (SocketCAN, UDP bus) with their factory.
target_sources(ehsteer_can PRIVATE
  address_claim.cc
  socketcan.cc
  transport.cc
  udp_bus.cc)
target_sources(can_tests PRIVATE
  test/address_claim_test.cc
  test/socketcan_test.cc
  test/udp_bus_test.cc)
