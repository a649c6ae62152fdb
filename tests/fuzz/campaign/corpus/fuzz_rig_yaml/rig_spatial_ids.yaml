serial: {device: /tmp/teleop_pneumatic}
natnet: {server: 127.0.0.1, multicast: true}
calibration: calibration_emulated.yaml
estimator: {kind: spatial, rigid_bodies: [1, 2, 3, 4], chart: bend_angle}
