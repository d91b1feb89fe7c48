# The wary stack: one Zenoh router and one container per service, all from the image that
# ./Dockerfile builds.
#
#   docker compose up              # the stack, wall-clock at 5 Hz, in turtlebot3_world
#   wary up                        # the same services as local processes (no Docker needed):
#                                  # it reads the commands, environment and depends_on below
#
# Every service connects to the router (NAV_CONNECT) and listens on its own container
# address (NAV_LISTEN) so that peers, which learn each other's locators from the router,
# can connect directly: a zenoh 1.10 router does not forward between two peers.
# Healthchecks ask the service's status queryable (`python -m common.health NAME`), and
# depends_on waits for them, so the sim starts ticking only once its consumers listen.
#
# Security (TLS, and an ACL that lets only the arbiter publish nav/*/cmd_vel) is Zenoh
# configuration, not code: see "Security" in README.md.

x-service: &service
  image: wary:latest
  build: .
  environment: &environment
    NAV_ROBOT: tb3
    NAV_CONNECT: tcp/zenoh:7447
    NAV_LISTEN: tcp/0.0.0.0:7448
  depends_on: &on-router
    zenoh:
      condition: service_started
  restart: unless-stopped
  stop_grace_period: 5s

services:
  zenoh:
    image: eclipse/zenoh:1.10.2
    command: ["--listen", "tcp/0.0.0.0:7447", "--no-multicast-scouting"]
    ports:
      - "7447:7447"
    restart: unless-stopped

  expert:
    <<: *service
    command: ["python", "-m", "services.expert"]
    healthcheck:
      test: ["CMD", "python", "-m", "common.health", "expert"]
      interval: 5s
      timeout: 5s
      retries: 12

  sim:
    <<: *service
    command: ["python", "-m", "services.sim", "--world", "turtlebot3_world", "--drive", "expert"]
    healthcheck:
      test: ["CMD", "python", "-m", "common.health", "sim"]
      interval: 5s
      timeout: 5s
      retries: 12
    depends_on:
      <<: *on-router
      expert:
        condition: service_healthy
