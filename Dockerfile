# PlatoonLab study server.
#   docker build -t platoonlab .
#   docker run -d --name platoonlab -p 8080:8080 -v platoonlab-data:/data platoonlab
#   docker exec platoonlab platoonlab token create --db /data/platoonlab.sqlite --user alice
# The build stage runs the same set-up script as the README and the test suite
# (all but the browser test, which needs Chromium); the runtime stage holds the
# binary, the dashboard with its npm libraries and the migrations, runs as a
# non-root user, keeps the database on a volume and listens on 0.0.0.0 with
# tokens required. The server's own HTTP defences hold here without a proxy (a
# 10 s deadline per request, at most 24 connections per client address, one
# byte range, gzip at level 1: docs/api.md). Behind a reverse proxy on the
# host, add --trust-proxy with the proxy's address as the container sees it.

FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN rm -rf build build-* web/node_modules \
 && scripts/setup.sh \
 && ctest --test-dir build --output-on-failure --timeout 900 -E '^web_browser$' \
 && (cd web && npm prune --omit=dev --no-audit --no-fund)

FROM debian:12-slim AS runtime
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libcpp-httplib0.11 libnlopt-cxx0 libsqlite3-0 libssl3 libstdc++6 ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin platoonlab \
 && mkdir -p /data && chown platoonlab:platoonlab /data
COPY --from=build /src/build/platoonlab /usr/local/bin/platoonlab
COPY --from=build /src/web /opt/platoonlab/web
COPY --from=build /src/migrations /opt/platoonlab/migrations
USER platoonlab
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8080
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.1\\r\\nHost: localhost\\r\\nConnection: close\\r\\n\\r\\n' >&3 && head -n 1 <&3 | grep -q ' 200 '"]
# SIGTERM (docker stop) lets running chunks finish and exits within 5 s.
STOPSIGNAL SIGTERM
ENTRYPOINT ["platoonlab"]
CMD ["serve", "--listen", "0.0.0.0:8080", "--db", "/data/platoonlab.sqlite", \
     "--web", "/opt/platoonlab/web", "--auth", "on"]
