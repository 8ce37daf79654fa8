# gridscand's systemd files (docs/systemd.md): the unit, its user, the udev rules for the rig's
# devices and the config the unit reads. The unit is made twice from gridscand.service.in: in the
# build tree for the build's gridscand (what the systemd tests verify), and for `cmake --install`
# with the installed paths.
include(GNUInstallDirs)

set(GRIDSCAN_SYSTEMD_UNIT_DIR "${CMAKE_INSTALL_PREFIX}/lib/systemd/system"
    CACHE PATH "Where `cmake --install` puts gridscand.service")
set(GRIDSCAN_SYSUSERS_DIR "${CMAKE_INSTALL_PREFIX}/lib/sysusers.d"
    CACHE PATH "Where `cmake --install` puts gridscan.conf (sysusers.d)")
set(GRIDSCAN_UDEV_RULES_DIR "${CMAKE_INSTALL_PREFIX}/lib/udev/rules.d"
    CACHE PATH "Where `cmake --install` puts 70-gridscan.rules")
set(GRIDSCAN_CONFIG_DIR "${CMAKE_INSTALL_FULL_SYSCONFDIR}/gridscan"
    CACHE PATH "Where `cmake --install` puts gridscand.toml, the config the unit names")

function(gridscan_unit output gridscand config docs)
  set(GRIDSCAND "${gridscand}")
  set(GRIDSCAN_CONFIG "${config}")
  set(GRIDSCAN_DOC_DIR "${docs}")
  configure_file(gridscand.service.in ${output}.in @ONLY)
  file(GENERATE OUTPUT ${output} INPUT ${output}.in)
endfunction()

# In the build tree, beside the config it names; `build/<preset>/systemd/gridscand.service`.
configure_file(gridscand.toml ${CMAKE_CURRENT_BINARY_DIR}/gridscand.toml COPYONLY)
gridscan_unit(${CMAKE_CURRENT_BINARY_DIR}/gridscand.service "$<TARGET_FILE:gridscand>"
              ${CMAKE_CURRENT_BINARY_DIR}/gridscand.toml ${PROJECT_SOURCE_DIR}/docs)
gridscan_unit(${CMAKE_CURRENT_BINARY_DIR}/install/gridscand.service
              ${CMAKE_INSTALL_FULL_BINDIR}/gridscand ${GRIDSCAN_CONFIG_DIR}/gridscand.toml
              ${CMAKE_INSTALL_FULL_DOCDIR})

install(TARGETS gridscand RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/install/gridscand.service
        DESTINATION ${GRIDSCAN_SYSTEMD_UNIT_DIR})
install(FILES sysusers.conf DESTINATION ${GRIDSCAN_SYSUSERS_DIR} RENAME gridscan.conf)
install(FILES gridscan.rules DESTINATION ${GRIDSCAN_UDEV_RULES_DIR} RENAME 70-gridscan.rules)
install(FILES gridscand.toml DESTINATION ${GRIDSCAN_CONFIG_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/systemd.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
