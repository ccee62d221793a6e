# One step of the install tests (see CMakeLists.txt beside this file):
#   cmake -DSTEP=<install|plugins|third-party|c-plugin|c-consumer> -DPREFIX=... -DWORK=... ... -P install_test.cmake
#
# Everything a step runs from the install uses only the installed files: no build-tree path reaches the
# examples (they get CMAKE_PREFIX_PATH or PKG_CONFIG_PATH), and the programs run with ATTITUDE_PLUGIN_PATH,
# ATTITUDE_DATASETS and LD_LIBRARY_PATH unset unless a step sets the plugin path on purpose.
cmake_minimum_required(VERSION 3.20)

set(PLUGIN_DIR ${PREFIX}/${LIBDIR}/attitude/plugins)
set(ATTITUDE ${PREFIX}/${BINDIR}/attitude)
string(REPLACE "," ";" PLUGINS "${PLUGINS}")
set(CLEAN_ENV ${CMAKE_COMMAND} -E env --unset=ATTITUDE_PLUGIN_PATH --unset=ATTITUDE_DATASETS --unset=LD_LIBRARY_PATH)

# run(<name> <command...>): runs the command in ${WORK}/${STEP}, fails the test with its output if it fails;
# its stdout is left in <name>.out.
function(run name)
  file(MAKE_DIRECTORY ${WORK}/${STEP})
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${WORK}/${STEP} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  file(WRITE ${WORK}/${STEP}/${name}.out "${out}")
  string(REPLACE ";" " " cmd "${ARGN}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (${rc}):\n  ${cmd}\n--- stdout:\n${out}\n--- stderr:\n${err}")
  endif()
  message(STATUS "${name}: ok\n${out}")
endfunction()

# configure_and_build(<source> <build> <language flags...>): an out-of-tree CMake project on the install.
function(configure_and_build src bin)
  file(REMOVE_RECURSE ${bin})
  set(opts -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${PREFIX}
      -DCMAKE_C_COMPILER=${CC} -DCMAKE_CXX_COMPILER=${CXX}
      "-DCMAKE_C_FLAGS=-Werror ${EXTRA_FLAGS}" "-DCMAKE_CXX_FLAGS=-Werror ${EXTRA_FLAGS}"
      "-DCMAKE_MODULE_LINKER_FLAGS=${EXTRA_FLAGS}")
  if(LAUNCHER)
    list(APPEND opts -DCMAKE_C_COMPILER_LAUNCHER=${LAUNCHER} -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
  endif()
  get_filename_component(name ${src} NAME)
  run(configure-${name} ${CLEAN_ENV} ${CMAKE_COMMAND} -S ${src} -B ${bin} ${opts})
  run(build-${name} ${CMAKE_COMMAND} --build ${bin})
endfunction()

function(check_exports module)
  run(exports-check ${CMAKE_COMMAND} -DFILE=${module} -P ${SOURCE_DIR}/tests/abi/check_exports.cmake)
endfunction()

# The graph every run step uses: the repository's BROAD trial, a metrics table and per-sample estimates.
function(write_graph path filters)
  file(WRITE ${path} "experiment: install-test
inputs:
  - {name: broad, type: broad, paths: [\"${TRIAL}\"]}
filters:
${filters}sinks:
  - {type: metrics, metrics: [broad], out: broad.csv, print: false}
  - {type: estimates, dir: estimates}
")
endfunction()

get_filename_component(TRIAL_NAME ${TRIAL} NAME_WE)

if(STEP STREQUAL "install")
  # --------------------------------------------------------------------------------------------------
  file(REMOVE_RECURSE ${PREFIX} ${WORK})
  run(install ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX})
  set(expected
    ${BINDIR}/attitude
    ${LIBDIR}/libattitude_host.so ${LIBDIR}/libattitude_host.so.0
    ${INCLUDEDIR}/attitude/plugin.h ${INCLUDEDIR}/attitude/plugin_sdk.hpp ${INCLUDEDIR}/attitude/plugin_math.hpp
    ${INCLUDEDIR}/attitude/plugin_frame.hpp ${INCLUDEDIR}/attitude/plugin_eigen.hpp
    ${INCLUDEDIR}/attitude/plugin_quaternion_kf.hpp
    ${INCLUDEDIR}/attitude/host.h
    ${LIBDIR}/cmake/attitude/attitudeConfig.cmake ${LIBDIR}/cmake/attitude/attitudeConfigVersion.cmake
    ${LIBDIR}/cmake/attitude/attitudeTargets.cmake ${LIBDIR}/cmake/attitude/AttitudePlugin.cmake
    ${LIBDIR}/cmake/attitude/attitude_plugin.map
    ${LIBDIR}/pkgconfig/attitude.pc ${LIBDIR}/pkgconfig/attitude-plugin.pc)
  foreach(p ${PLUGINS})
    list(APPEND expected ${LIBDIR}/attitude/plugins/${p}.so)
  endforeach()
  foreach(f ${expected})
    if(NOT EXISTS ${PREFIX}/${f})
      message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
    endif()
  endforeach()
  # Relocatable: no installed text file names the build tree or the prefix (they find it at run time).
  file(GLOB_RECURSE texts ${PREFIX}/${LIBDIR}/cmake/*.cmake ${PREFIX}/${LIBDIR}/pkgconfig/*.pc)
  foreach(f ${texts})
    file(READ ${f} content)
    foreach(bad ${BUILD_DIR} ${SOURCE_DIR} ${PREFIX})
      string(FIND "${content}" "${bad}" at)
      if(NOT at EQUAL -1)
        message(FATAL_ERROR "${f} names ${bad}: the installed package would not be relocatable")
      endif()
    endforeach()
  endforeach()
  list(LENGTH expected n)
  message(STATUS "installed into ${PREFIX}: all ${n} expected files present")

elseif(STEP STREQUAL "plugins")
  # --------------------------------------------------------------------------------------------------
  # From the prefix and from a moved copy of it: every project plugin, from <prefix>/<libdir>/attitude/plugins.
  set(moved ${WORK}/plugins/moved-prefix)
  file(REMOVE_RECURSE ${moved})
  file(COPY ${PREFIX}/ DESTINATION ${moved})
  foreach(root ${PREFIX} ${moved})
    # COLUMNS: wide enough that no file path is wrapped, however deep the prefix lies.
    execute_process(COMMAND ${CLEAN_ENV} COLUMNS=100000 ${root}/${BINDIR}/attitude plugins RESULT_VARIABLE rc
                    OUTPUT_VARIABLE out
                    ERROR_VARIABLE err WORKING_DIRECTORY ${WORK})
    if(NOT rc EQUAL 0 OR NOT err STREQUAL "")
      message(FATAL_ERROR "${root}/${BINDIR}/attitude plugins: status ${rc}\n${out}\n${err}")
    endif()
    foreach(p ${PLUGINS})
      string(FIND "${out}" " ${root}/${LIBDIR}/attitude/plugins/${p}.so\n" at)
      if(at EQUAL -1)
        message(FATAL_ERROR "attitude plugins (from ${root}) does not list ${root}/${LIBDIR}/attitude/plugins/${p}.so:\n${out}")
      endif()
    endforeach()
    list(LENGTH PLUGINS n)
    string(FIND "${out}" "\n${n} filter(s) in ${n} plugin file(s)" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "expected exactly the ${n} project plugins:\n${out}")
    endif()
    message(STATUS "${root}/${BINDIR}/attitude plugins: the ${n} project plugins, no environment:\n${out}")
  endforeach()

elseif(STEP STREQUAL "third-party")
  # --------------------------------------------------------------------------------------------------
  set(bin ${WORK}/third-party/build)
  configure_and_build(${SOURCE_DIR}/examples/third-party-plugin ${bin})
  check_exports(${bin}/example_complementary.so)
  # Its own install rule, into a prefix of its own.
  run(install-example ${CMAKE_COMMAND} --install ${bin} --prefix ${WORK}/third-party/prefix)
  set(dir ${WORK}/third-party/prefix/${LIBDIR}/attitude/plugins)
  if(NOT EXISTS ${dir}/example_complementary.so)
    message(FATAL_ERROR "the example's install rule did not put the plugin into ${dir}")
  endif()
  # With both gains 0 the corrections vanish and the filter is strapdown integration from the same TRIAD
  # start as the project's `gyro` plugin: the estimates must be the same numbers (same operations), which
  # also shows that the graph's parameters reach the out-of-tree plugin.
  write_graph(${WORK}/third-party/graph.yaml "  - {plugin: org.example.complementary, name: comp}
  - {plugin: complementary, name: comp0, params: {k_acc: 0, k_mag: 0}}
  - gyro
")
  run(attitude-run ${CLEAN_ENV} ATTITUDE_PLUGIN_PATH=${dir} ${ATTITUDE} run graph.yaml -o out -q)
  set(est ${WORK}/third-party/out/estimates/${TRIAL_NAME})
  run(gain0-equals-gyro ${CHECK} compare ${est}/comp0.csv ${est}/gyro.csv 0)
  # The accelerometer correction removes the tilt drift of pure integration (trial 01 is undisturbed).
  run(tilt-corrected ${CHECK} less ${WORK}/third-party/out/broad.csv comp gyro inclination)

elseif(STEP STREQUAL "c-plugin")
  # --------------------------------------------------------------------------------------------------
  set(bin ${WORK}/c-plugin/build)
  configure_and_build(${SOURCE_DIR}/examples/c-plugin ${bin})
  check_exports(${bin}/example_c_compass.so)
  # The same plugin with pkg-config and the compiler alone (attitude-plugin.pc), as its CMakeLists.txt shows.
  set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
  find_program(PKG_CONFIG pkg-config REQUIRED)
  execute_process(COMMAND ${PKG_CONFIG} --cflags attitude-plugin OUTPUT_VARIABLE cflags OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE rc1)
  execute_process(COMMAND ${PKG_CONFIG} --variable=version_script attitude-plugin OUTPUT_VARIABLE map
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc2)
  if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0 OR NOT EXISTS "${map}")
    message(FATAL_ERROR "pkg-config attitude-plugin: cflags '${cflags}', version_script '${map}'")
  endif()
  separate_arguments(cflags UNIX_COMMAND "${cflags}")
  separate_arguments(extra UNIX_COMMAND "${EXTRA_FLAGS}")
  file(MAKE_DIRECTORY ${WORK}/c-plugin/pkgconfig-build)
  run(pkgconfig-build ${CC} -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror ${extra} -fPIC -shared -fvisibility=hidden
      ${cflags} -Wl,--version-script=${map} -Wl,-z,defs -o ${WORK}/c-plugin/pkgconfig-build/example_c_compass.so
      ${SOURCE_DIR}/examples/c-plugin/c_compass.c -lm)
  check_exports(${WORK}/c-plugin/pkgconfig-build/example_c_compass.so)
  run(describe-pkgconfig-build ${CLEAN_ENV} ${ATTITUDE} describe org.example.c_compass -p ${WORK}/c-plugin/pkgconfig-build)
  # TRIAD has a closed form: this C implementation and the project's `triad` plugin (C++) compute the same
  # attitude up to rounding (~1e-15), and each estimates file rounds to 12 significant digits (<= 5e-13 per
  # component), so they agree to 2e-12.
  write_graph(${WORK}/c-plugin/graph.yaml "  - {plugin: org.example.c_compass, name: ccompass}
  - triad
")
  run(attitude-run ${CLEAN_ENV} ATTITUDE_PLUGIN_PATH=${bin} ${ATTITUDE} run graph.yaml -o out -q)
  set(est ${WORK}/c-plugin/out/estimates/${TRIAL_NAME})
  run(equals-triad ${CHECK} compare ${est}/ccompass.csv ${est}/triad.csv 2e-12)

elseif(STEP STREQUAL "c-consumer")
  # --------------------------------------------------------------------------------------------------
  set(dir ${WORK}/c-consumer)
  file(REMOVE_RECURSE ${dir})
  file(MAKE_DIRECTORY ${dir})
  set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
  find_program(PKG_CONFIG pkg-config REQUIRED)
  execute_process(COMMAND ${PKG_CONFIG} --cflags --libs attitude OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE rc1)
  execute_process(COMMAND ${PKG_CONFIG} --variable=libdir attitude OUTPUT_VARIABLE libdir OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE rc2)
  if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0)
    message(FATAL_ERROR "pkg-config attitude failed (PKG_CONFIG_PATH=$ENV{PKG_CONFIG_PATH})")
  endif()
  separate_arguments(flags UNIX_COMMAND "${flags}")
  separate_arguments(extra UNIX_COMMAND "${EXTRA_FLAGS}")
  # Compiled as C99 with strict warnings: host.h is clean C.
  run(build ${CC} -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror ${extra} -o ${dir}/c_consumer
      ${SOURCE_DIR}/examples/c-consumer/main.c ${flags} -Wl,-rpath,${libdir})
  # The example's own Makefile, when make is available (it does the same).
  find_program(MAKE_PROGRAM NAMES make gmake)
  if(MAKE_PROGRAM)
    file(MAKE_DIRECTORY ${dir}/make)
    run(make ${CMAKE_COMMAND} -E chdir ${dir}/make ${MAKE_PROGRAM} -f ${SOURCE_DIR}/examples/c-consumer/Makefile
        CC=${CC} "CFLAGS=-O2 ${EXTRA_FLAGS}")
  endif()

  # The same recording for both: the trial as CSV (exact values and times) for the C consumer, the .mat for
  # `attitude run`. The consumer and the runner feed the same samples through the same plugin code, so the
  # attitudes are the same doubles; the estimates file rounds to 12 significant digits (<= 5e-13 per
  # component), hence the tolerance 1e-12 (the issue asks for 1e-9).
  run(broad-csv ${CHECK} broad-csv ${TRIAL} ${dir}/trial.csv)
  write_graph(${dir}/graph.yaml "  - {plugin: madgwick, name: broad_tagp, params: {beta: 0.12, zeta: 0}}
  - {plugin: madgwick, name: c_code, params: {mag_reference_scale: half, gradient_frame: nwu}}
")
  run(attitude-run ${CLEAN_ENV} ${ATTITUDE} run graph.yaml -o out -q)
  set(est ${dir}/out/estimates/${TRIAL_NAME})
  run(consumer-broad-tagp ${CLEAN_ENV} ${dir}/c_consumer ${dir}/trial.csv madgwick beta=0.12 zeta=0)
  run(final-broad-tagp ${CHECK} final ${est}/broad_tagp.csv ${dir}/consumer-broad-tagp.out 1e-12)
  run(consumer-c-code ${CLEAN_ENV} ${dir}/c_consumer ${dir}/trial.csv madgwick mag_reference_scale=half
      gradient_frame=nwu)
  run(final-c-code ${CHECK} final ${est}/c_code.csv ${dir}/consumer-c-code.out 1e-12)
  if(MAKE_PROGRAM)
    run(consumer-make ${CLEAN_ENV} ${dir}/make/c_consumer ${dir}/trial.csv madgwick beta=0.12 zeta=0)
    run(final-make ${CHECK} final ${est}/broad_tagp.csv ${dir}/consumer-make.out 1e-12)
  endif()

else()
  message(FATAL_ERROR "unknown STEP '${STEP}'")
endif()
