# Sourced by the bench scripts that run a server. Needs $bin (the platoonlab
# binary) and $tmp (the script's temporary folder).
#
# start_serve NAME ARGS...: starts `$bin serve --listen 127.0.0.1:0 ARGS...`
# in the background, its stdout in $tmp/NAME.out and stderr in $tmp/NAME.err;
# sets pid and port (read from the "dashboard at" line). Exits 1 with the
# server's log if the server exits or no port appears within 10 s.
start_serve() {
  local name=$1
  shift
  # Emptied here, not by the redirection below: that one runs in the
  # background child, and the loop could read a previous server's port first.
  : >"$tmp/$name.out"
  "$bin" serve --listen 127.0.0.1:0 "$@" >"$tmp/$name.out" 2>"$tmp/$name.err" &
  pid=$!
  port=""
  for _ in $(seq 100); do
    port=$(sed -n 's|.*dashboard at http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$tmp/$name.out")
    [ -n "$port" ] && break
    kill -0 "$pid" 2>/dev/null || break  # it exited: no port will come
    sleep 0.1
  done
  if [ -z "$port" ]; then
    echo "$(basename "$0" .sh): the server did not start" >&2
    cat "$tmp/$name.err" >&2
    exit 1
  fi
}
