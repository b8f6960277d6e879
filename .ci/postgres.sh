# A throw-away PostgreSQL server for the tests that need one (sourced by .ci/run and .ci/tests):
#   postgres_install  installs Debian's PostgreSQL when it is missing (it needs the network: before .ci/tests);
#   postgres_start  installs it when missing, creates a cluster in a temporary folder on a
#                   free local port, starts it and exports AARB_TEST_POSTGRES (the URL the tests use);
#   postgres_stop   stops the server and deletes the cluster (.ci/run traps it on exit, failure included).
PG_DIR=""
PG_BIN=""

postgres_find() {
    PG_BIN=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -1)
    [ -n "$PG_BIN" ] && [ -x "$PG_BIN/initdb" ]
}

postgres_install() {
    postgres_find && return 0
    echo "PostgreSQL is missing: installing Debian's package"
    if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
    $SUDO apt-get update -qq && $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql >/dev/null
    postgres_find || { echo "no PostgreSQL after installing it"; return 1; }
}

postgres_start() {
    postgres_install
    PG_DIR=$(mktemp -d /tmp/aarb-pg.XXXXXX)
    local port run_as=()
    port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
    if [ "$(id -u)" = 0 ]; then  # initdb refuses to run as root: the cluster belongs to the postgres user
        id postgres >/dev/null 2>&1 || useradd --system --no-create-home postgres
        chown postgres "$PG_DIR"
        run_as=(runuser -u postgres --)
    fi
    "${run_as[@]}" "$PG_BIN/initdb" -D "$PG_DIR/data" -U aarb --auth=trust -E UTF8 >/dev/null
    "${run_as[@]}" "$PG_BIN/pg_ctl" -D "$PG_DIR/data" -l "$PG_DIR/server.log" -w \
        -o "-p $port -k $PG_DIR -c listen_addresses=127.0.0.1 -c max_connections=200 -c fsync=off" start >/dev/null
    "${run_as[@]}" "$PG_BIN/createdb" -h 127.0.0.1 -p "$port" -U aarb aarb_test
    export AARB_TEST_POSTGRES="postgresql://aarb@127.0.0.1:$port/aarb_test"
    echo "PostgreSQL $("$PG_BIN/postgres" --version | awk '{print $3}') for the tests: $AARB_TEST_POSTGRES"
}

postgres_stop() {
    [ -n "$PG_DIR" ] || return 0
    local run_as=()
    [ "$(id -u)" = 0 ] && run_as=(runuser -u postgres --)
    "${run_as[@]}" "$PG_BIN/pg_ctl" -D "$PG_DIR/data" -m fast -w stop >/dev/null 2>&1 || true
    rm -rf "$PG_DIR"
    PG_DIR=""
}
