# Zero-copy topics between processes over iceoryx 2.0 (Debian): messages, typed ports, the runtime, RouDi.
add_library(agi_ipc STATIC
  convert.cpp daemon.cpp iceoryx_setup.cpp runtime.cpp memory_config.cpp roudi.cpp port.cpp waiter.cpp)
# iceoryx's headers stay inside these .cpp files (port.hpp forward-declares its two classes): its include
# directories are PRIVATE, and its imported targets make them SYSTEM headers, so -Werror applies to ours only.
target_link_libraries(agi_ipc
  PUBLIC agi_core agi_options Threads::Threads
  PRIVATE iceoryx_posh::iceoryx_posh iceoryx_posh::iceoryx_posh_roudi iceoryx_posh::iceoryx_posh_config
          iceoryx_hoofs::iceoryx_hoofs)
# GCC 12 sees "potential null pointer dereference" in iceoryx's cxx::expected / cxx::variant once they are inlined
# into our functions (get_error(), value() after has_error()); the warning points into iceoryx's code paths, not a
# dereference of ours, so it is off for the files that call iceoryx, and only there.
set_source_files_properties(iceoryx_setup.cpp runtime.cpp memory_config.cpp roudi.cpp port.cpp waiter.cpp
                            PROPERTIES COMPILE_OPTIONS "-Wno-null-dereference")
