# The UDP impairment relay over real sockets on 127.0.0.1.
teleloco_add_test(test_udp_impairment_relay SOURCES test_udp_impairment_relay.cpp
  LIBS teleloco_sim_network THREADED)
