# idl/PROTOCOL.md's topic tables against the nodes' declarations (idl/protocol_tables.py,
# which runs aar-scenario --wiring on every shipped scenario): no DDS, no simulation.
if(TARGET aar_scenario AND TARGET aar_roles)
  add_test(NAME Protocol.TablesMatchTheNodes
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/idl/protocol_tables.py --build ${CMAKE_BINARY_DIR} --check)
  add_test(NAME Protocol.TablesCheckNamesTheDifferingRow
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_protocol_tables.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(Protocol.TablesMatchTheNodes Protocol.TablesCheckNamesTheDifferingRow
                       PROPERTIES TIMEOUT 120 LABELS protocol)
endif()
