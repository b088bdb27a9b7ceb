# skelarm in GitLab CI: build, gate a scenario, keep the run folder as an artifact, publish the
# JUnit results (merge-request widget and the pipeline's Tests tab) and show summary.md.
# Copy into .gitlab-ci.yml.
skelarm-gate:
  image: debian:bookworm
  stage: test
  before_script:
    - apt-get update
    - xargs -a .ci/debian-packages.txt apt-get install -y --no-install-recommends
  script:
    - cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
    - cmake --build build -j2 --target skelarm
    # A baseline fetched from an earlier pipeline (optional); exit 1 fails the job.
    - BASELINE=""
    - if [ -f baseline/metrics.json ]; then BASELINE="--baseline baseline/metrics.json"; fi
    - ./build/tools/skelarm run scenarios/reach.toml --out out/reach $BASELINE --json > out-reach.json || status=$?
    - cat out/reach/summary.md  # the summary in the job log
    - exit ${status:-0}
  artifacts:
    when: always
    paths:
      - out/reach/
      - out-reach.json
    reports:
      junit: out/reach/junit.xml
