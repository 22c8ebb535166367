#!/bin/bash
# mdfbake as the action of a build system, end to end (tests/bazel/CMakeLists.txt):
#   bazel_test.sh disk-cache   MDFBAKE SOURCE_DIR WORK_DIR
#     the example workspace (bazel/example: four tiny scenes, its BUILD file the one
#     `mdfbake emit bazel` writes) built in Bazel's sandbox with --disk_cache; after
#     `bazel clean`, built again: every action a cache hit (Bazel's execution log), the
#     outputs byte for byte the same but those declared as timings.
#   bazel_test.sh remote-cache MDFBAKE SOURCE_DIR WORK_DIR
#     two copies of the workspace (two output bases) sharing --remote_cache, served by
#     nginx with WebDAV PUT on 127.0.0.1: the second runs no action.
#   bazel_test.sh ninja        MDFBAKE SOURCE_DIR WORK_DIR
#     the Ninja file of `mdfbake emit ninja`: ninja bakes every scene, then nothing, then
#     exactly the scene whose input (its scene file, or a map it reads) was touched.
# Exits 77 (skipped, with a message) where Bazel, nginx or ninja is missing.
set -euo pipefail
mode=$1
exe=$(readlink -f "$2")
src=$(readlink -f "$3")
work=$4

skip() {
  echo "SKIPPED: $*"
  exit 77
}
fail() {
  echo "FAILED: $*" >&2
  exit 1
}

rm -rf "$work"
mkdir -p "$work"
work=$(readlink -f "$work")

# A copy of the example workspace at $1, with the program under test in tools/bin/.
workspace() {
  mkdir -p "$1"
  cp -r "$src/bazel/example/scenes" "$src/bazel/example/tools" "$src/bazel/example/WORKSPACE" \
    "$src/bazel/example/BUILD.bazel" "$1/"
  cp "$src/bazel/mdfbake.bzl" "$1/mdfbake.bzl"
  rm -rf "$1/tools/bin"
  mkdir "$1/tools/bin"
  ln -s "$exe" "$1/tools/bin/mdfbake"
  ln -s "$(dirname "$exe")/mdfbake-oiio.so" "$1/tools/bin/mdfbake-oiio.so"
}

# Bazel with its state under the test's directory: a server that ends when the test does.
bazel_in() {
  local dir=$1
  shift
  (cd "$dir" && bazel --output_user_root="$work/bazel-root" --max_idle_secs=30 "$@")
}
shutdown_all() {
  for d in "$work"/ws*; do
    [ -d "$d" ] && bazel_in "$d" shutdown >/dev/null 2>&1 || true
  done
  [ -f "$work/nginx.pid" ] && kill "$(cat "$work/nginx.pid")" 2>/dev/null || true
}
trap shutdown_all EXIT

common=(--jobs=2 --spawn_strategy=sandboxed --nosandbox_debug --noshow_progress --color=no --curses=no)

# Spawns and cache hits in an execution log (Bazel 4: one JSON object a spawn).
spawns() { grep -c '"mnemonic": "MdfbakeBake"' "$1" || true; }
hits() { grep -c '"remoteCacheHit": true' "$1" || true; }

case $mode in
disk-cache)
  command -v bazel >/dev/null || skip "no bazel (Debian bazel-bootstrap; scripts/setup.sh installs it)"
  ws=$work/ws1
  workspace "$ws"
  # The BUILD file is what emit writes from the scenes today.
  (cd "$ws" && "$exe" emit bazel scenes/*.toml -o emitted.bazel)
  cmp "$ws/BUILD.bazel" "$ws/emitted.bazel" ||
    fail "bazel/example/BUILD.bazel is not what mdfbake emit bazel writes: regenerate it"
  rm "$ws/emitted.bazel"
  bazel_in "$ws" build "${common[@]}" --disk_cache="$work/disk-cache" \
    --execution_log_json_file="$work/first.json" //:all
  [ "$(spawns "$work/first.json")" -eq 4 ] || fail "first build: $(spawns "$work/first.json") bakes, not 4"
  [ "$(hits "$work/first.json")" -eq 0 ] || fail "first build: cache hits in an empty cache"
  cp -rL "$ws/bazel-bin" "$work/first-bin"
  bazel_in "$ws" clean
  bazel_in "$ws" build "${common[@]}" --disk_cache="$work/disk-cache" \
    --execution_log_json_file="$work/second.json" //:all
  [ "$(spawns "$work/second.json")" -eq 4 ] || fail "second build: $(spawns "$work/second.json") spawns, not 4"
  [ "$(hits "$work/second.json")" -eq 4 ] || fail "second build: $(hits "$work/second.json") of 4 from the cache"
  # Every declared output is there, the same bytes as the first build's.
  n=0
  for target in brushed engine isotropic pitted; do
    for f in $(sed -n "/name = \"$target\"/,/^)/p" "$ws/BUILD.bazel" | sed -n '/outs = \[/,/\]/p' |
      grep -o '"[^"]*"' | tr -d '"'); do
      [ -f "$ws/bazel-bin/$target/$f" ] || fail "$target/$f: declared, not in bazel-bin"
      cmp -s "$ws/bazel-bin/$target/$f" "$work/first-bin/$target/$f" ||
        fail "$target/$f: not the first build's bytes"
      n=$((n + 1))
    done
  done
  [ "$n" -gt 20 ] || fail "only $n outputs declared"
  echo "disk cache: 4 bakes, then 4 of 4 from the cache after bazel clean; $n outputs the same"
  ;;
remote-cache)
  command -v bazel >/dev/null || skip "no bazel (Debian bazel-bootstrap; scripts/setup.sh installs it)"
  nginx=$(command -v nginx || echo /usr/sbin/nginx)
  [ -x "$nginx" ] || skip "no nginx (Debian nginx; scripts/setup.sh installs it)"
  mkdir -p "$work/cache" "$work/nginx-tmp"
  started=
  for try in 1 2 3 4 5 6 7 8; do
    port=$((20000 + (RANDOM % 20000)))
    cat >"$work/nginx.conf" <<EOF
user root;
daemon on;
worker_processes 1;
pid $work/nginx.pid;
error_log $work/nginx-error.log;
events { worker_connections 64; }
http {
  access_log off;
  client_body_temp_path $work/nginx-tmp/body;
  proxy_temp_path $work/nginx-tmp/proxy;
  fastcgi_temp_path $work/nginx-tmp/fastcgi;
  uwsgi_temp_path $work/nginx-tmp/uwsgi;
  scgi_temp_path $work/nginx-tmp/scgi;
  server {
    listen 127.0.0.1:$port;
    root $work/cache;
    client_max_body_size 0;
    location / {
      dav_methods PUT;
      create_full_put_path on;
      dav_access user:rw group:rw all:r;
    }
  }
}
EOF
    if "$nginx" -p "$work" -c "$work/nginx.conf" -e "$work/nginx-error.log" 2>>"$work/nginx-start.log"; then
      started=1
      break
    fi
  done
  [ -n "$started" ] || fail "nginx did not start: $(cat "$work/nginx-start.log")"
  cache=(--remote_cache="http://127.0.0.1:$port")
  workspace "$work/ws1"
  workspace "$work/ws2"
  bazel_in "$work/ws1" build "${common[@]}" "${cache[@]}" \
    --execution_log_json_file="$work/first.json" //:all
  [ "$(spawns "$work/first.json")" -eq 4 ] || fail "first workspace: $(spawns "$work/first.json") bakes, not 4"
  [ "$(find "$work/cache/cas" -type f | wc -l)" -gt 20 ] || fail "nothing uploaded to $work/cache"
  bazel_in "$work/ws2" build "${common[@]}" "${cache[@]}" \
    --execution_log_json_file="$work/second.json" //:all 2>&1 | tee "$work/second.log"
  [ "$(hits "$work/second.json")" -eq 4 ] || fail "second workspace: $(hits "$work/second.json") of 4 from the remote cache"
  grep -q "4 remote cache hit" "$work/second.log" || fail "second workspace ran an action"
  cmp "$work/ws1/bazel-bin/brushed/normal.png" "$work/ws2/bazel-bin/brushed/normal.png"
  echo "remote cache: the second workspace took 4 of 4 bakes from nginx on port $port"
  ;;
ninja)
  command -v ninja >/dev/null || skip "no ninja (Debian ninja-build)"
  d=$work/ninja
  mkdir -p "$d/scenes" "$d/maps"
  cp "$src/bazel/example/scenes/isotropic.toml" "$src/bazel/example/scenes/brushed.toml" "$d/scenes/"
  # A scene that reads a map: the normal map of a bake outside the Ninja file.
  "$exe" bake --quiet --hermetic --allow-outside -o "$d/maps" "$src/bazel/example/scenes/pitted.toml"
  cat >"$d/scenes/mapped.toml" <<'EOF'
[render]
size = 24
techniques = ["nmap"]
[normal_map]
file = "../maps/normal.png"
[outputs]
dir = "out/mapped"
preview = "preview.png"
EOF
  sed -i 's|^\[outputs\]$|[outputs]\ndir = "out/isotropic"|' "$d/scenes/isotropic.toml"
  sed -i 's|^\[outputs\]$|[outputs]\ndir = "out/brushed"|' "$d/scenes/brushed.toml"
  (cd "$d" && "$exe" emit ninja scenes/*.toml -o build.ninja)
  bakes() { grep -c '^\[[0-9]*/[0-9]*\] mdfbake bake' "$1" || true; }
  (cd "$d" && ninja -j2) >"$work/first.log"
  [ "$(bakes "$work/first.log")" -eq 3 ] || fail "first ninja: $(bakes "$work/first.log") bakes, not 3"
  (cd "$d" && ninja -j2) >"$work/second.log"
  grep -q "no work to do" "$work/second.log" || fail "second ninja did work: $(cat "$work/second.log")"
  sleep 1.1 # a newer mtime than the outputs', whatever the file system's resolution
  touch "$d/maps/normal.png"
  (cd "$d" && ninja -j2) >"$work/third.log"
  [ "$(bakes "$work/third.log")" -eq 1 ] && grep -q "mdfbake bake scenes/mapped.toml" "$work/third.log" ||
    fail "touching maps/normal.png: $(cat "$work/third.log")"
  touch "$d/scenes/brushed.toml"
  (cd "$d" && ninja -j2) >"$work/fourth.log"
  [ "$(bakes "$work/fourth.log")" -eq 1 ] && grep -q "mdfbake bake scenes/brushed.toml" "$work/fourth.log" ||
    fail "touching scenes/brushed.toml: $(cat "$work/fourth.log")"
  (cd "$d" && ninja -j2) | grep -q "no work to do" || fail "ninja after the rebakes did work"
  echo "ninja: 3 bakes, none, then exactly the scene whose input was touched (a map, a scene)"
  ;;
*)
  fail "unknown mode $mode"
  ;;
esac
