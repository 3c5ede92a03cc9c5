# aar-domain-probe: which DDS participants are active on a domain (the launcher's check
# for runs of other hosts before it takes a domain; deploy/launcher/domains.py).
add_executable(aar_domain_probe main.cpp)
set_target_properties(aar_domain_probe PROPERTIES OUTPUT_NAME aar-domain-probe)
target_link_libraries(aar_domain_probe PRIVATE aar_common)
