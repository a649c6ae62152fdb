# The whole system in three containers: leader (Fast DDS, domain 0) and follower
# (Cyclone DDS, domain 1) on separate networks; only the delay emulator is on both, so
# every sample between them crosses it with the dissertation's delays (T_r 0.3 s, T_s 0.4 s).
#   podman-compose -f deploy/docker-compose.yml up        (or: docker compose ...)
# `record` (on both networks, it only listens) writes every sample of both domains as it
# arrived into ${TELEOP_OUT}/session.mcap, closed cleanly on `down` (docs/record.md).
# Nodes wait for their peers themselves (no healthcheck ordering: it does not run on
# every platform). Outputs land in ${TELEOP_OUT:-./out} (must be writable by uid 10001).
version: "3.8"

x-node: &node
  image: ${TELEOP_IMAGE:-localhost/teleop:latest}
  build:
    context: ..
    dockerfile: deploy/Containerfile
    args:
      BASE: ${TELEOP_BASE:-debian:bookworm-slim}
      ARTIFACTS: ${TELEOP_ARTIFACTS:-build}
  volumes:
    - ./dds:/etc/teleop/dds:ro
    - ./profiles:/etc/teleop/profiles:ro
    - ${TELEOP_OUT:-./out}:/out
  environment:
    FASTRTPS_DEFAULT_PROFILES_FILE: /etc/teleop/dds/fastdds-container.xml
    CYCLONEDDS_URI: file:///etc/teleop/dds/cyclonedds-container.xml
  stop_signal: SIGTERM
  stop_grace_period: 5s

services:
  follower:
    <<: *node
    networks: [follower_net]
    command: >-
      teleop_follower --config ${TELEOP_SCENARIO:-/etc/teleop/profiles/demo_spatial.yaml}
      --dds ${TELEOP_FOLLOWER_DDS:-cyclonedds} --domain 1 --log /out/follower
      --duration ${TELEOP_DURATION:-60} --peer-timeout 60

  delay:
    <<: *node
    networks: [leader_net, follower_net]
    command: >-
      teleop_delay --profile ${TELEOP_LINK_PROFILE:-/etc/teleop/profiles/dissertation.yaml}
      --leader-domain 0 --leader-dds ${TELEOP_LEADER_DDS:-fastdds}
      --follower-domain 1 --follower-dds ${TELEOP_FOLLOWER_DDS:-cyclonedds}
      --json /out/delay.json

  leader:
    <<: *node
    networks: [leader_net]
    command: >-
      teleop_leader --config ${TELEOP_SCENARIO:-/etc/teleop/profiles/demo_spatial.yaml}
      --dds ${TELEOP_LEADER_DDS:-fastdds} --domain 0 --log /out/leader
      --duration ${TELEOP_DURATION:-60} --peer-timeout 60

  record:
    <<: *node
    networks: [leader_net, follower_net]
    command: >-
      teleop_record --dds ${TELEOP_LEADER_DDS:-fastdds} --domain 0
      --dds2 ${TELEOP_FOLLOWER_DDS:-cyclonedds} --domain2 1 --out /out/session.mcap

networks:
  leader_net: {}
  follower_net: {}
