# The main job's operator timeline (sim time, s): see config/deployments/showcase.yaml.
operator_script:
  rate_hz: 50
  timeline:
    - {t: 0.0, enable: true}
    - {t: 1.0, v: 1.0}            # forward at 1 m/s
    - {t: 5.0, v: 0.0}
    - {t: 6.0, omega: 1.0}        # turn on the spot
    - {t: 9.0, omega: 0.0}
    - {t: 10.0, v: -0.5}          # back
    - {t: 12.0, v: 0.0}
