# Pieces the perf/ scripts share, sourced after `cd "$ROOT"` with BUILD_DIR
# set (docs/performance.md lists the scripts).

# perf_build TARGET...: the targets built in BUILD_DIR; when BUILD_DIR is
# build/openmp and has no first target yet, scripts/build configures and
# builds it first (the openmp preset).
perf_build() {
  if [[ ! -x "$BUILD_DIR/$1" ]]; then
    [[ "$BUILD_DIR" == build/openmp ]] && scripts/build >/dev/null
  fi
  cmake --build "$BUILD_DIR" --target "$@" -j2 >/dev/null
}

# perf_dpm: DPM, the dpm binary to time: as given (another build, e.g. an
# older one to compare with; nothing is built), else BUILD_DIR's, built.
perf_dpm() {
  if [[ -z "${DPM:-}" ]]; then
    perf_build dpm
    DPM="$BUILD_DIR/dpm"
  fi
}

# dpm_git BINARY: the commit the binary was built from (`dpm info`), else
# the checkout's.
dpm_git() {
  local g
  g=$("$1" info 2>/dev/null | sed -n 's/.*(git \([0-9a-f]*\).*/\1/p' | head -1)
  echo "${g:-$(git rev-parse --short HEAD)}"
}
