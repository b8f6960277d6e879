# A throw-away two-node Ray cluster on this machine for the tests that need one (sourced by .ci/tests and make test-ray):
#   ray_start  starts a head and a second node (one CPU each, dashboard off, token authentication with a new token
#              that is never printed) and exports AARB_TEST_RAY (the head's address) and RAY_AUTH_TOKEN_PATH; in
#              .ci/run's network namespace, whose only interface is loopback, nothing listens beyond it;
#   ray_stop   stops both nodes and deletes the token (.ci/tests traps it on exit, failure included).
RAY_TMP=""
RAY_BIN="${RAY_BIN:-.venv/bin}"

ray_start() {
    RAY_TMP=$(mktemp -d /tmp/aarb-ray.XXXXXX)
    (umask 077 && "$RAY_BIN/python" -c 'import secrets; print(secrets.token_hex(32))' > "$RAY_TMP/token")
    export RAY_AUTH_TOKEN_PATH="$RAY_TMP/token"
    local port head
    port=$("$RAY_BIN/python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
    local common=(--num-cpus 1 --disable-usage-stats --object-store-memory 200000000)
    "$RAY_BIN/ray" start --head --port "$port" --include-dashboard=false "${common[@]}" > "$RAY_TMP/head.log" 2>&1 \
        || { cat "$RAY_TMP/head.log"; return 1; }
    # the address the head registered (Ray replaces 127.0.0.1 by the node's own address when it has another)
    head=$(sed -n "s/.*ray start --address='\([^']*\)'.*/\1/p" "$RAY_TMP/head.log" | head -1)
    "$RAY_BIN/ray" start --address "$head" "${common[@]}" > "$RAY_TMP/node.log" 2>&1 \
        || { cat "$RAY_TMP/node.log"; return 1; }
    export AARB_TEST_RAY="$head"
    echo "Ray $("$RAY_BIN/ray" --version | awk '{print $3}') for the tests: a head and a second node at $AARB_TEST_RAY"
}

ray_stop() {
    [ -n "$RAY_TMP" ] || return 0
    # this cluster's processes only (`ray stop` would stop every Ray node of the machine): those naming its head's
    # port, and their children (each raylet's agents and workers)
    local port="${AARB_TEST_RAY##*:}" pid
    if [ -n "$port" ]; then
        for pid in $(pgrep -f "[:=]$port( |$)" || true); do
            pkill -KILL -P "$pid" 2>/dev/null || true
            kill -KILL "$pid" 2>/dev/null || true
        done
    fi
    rm -rf "$RAY_TMP"
    RAY_TMP=""
}
