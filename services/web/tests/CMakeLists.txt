# The server on loopback sockets, with a Beast client: files, WebSocket sessions, slow clients.
coopnav_test(NAME web_server_tests LABEL unit TIMEOUT 60
  SOURCES server_test.cpp
  LIBS coopnav::web Boost::boost)
