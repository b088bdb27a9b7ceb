# skelarm in GitHub Actions: build, gate a scenario (thresholds and a baseline), upload the run
# folder, publish the JUnit results and show summary.md on the run page.
# Copy to .github/workflows/skelarm.yml. Debian container: the packages come from
# .ci/debian-packages.txt, exactly as the README's build commands.
name: skelarm
on: [push, pull_request]

jobs:
  gate:
    runs-on: ubuntu-latest
    container: debian:bookworm
    permissions:
      contents: read
      checks: write        # the JUnit report below publishes a check run
    steps:
      - uses: actions/checkout@v4

      - name: Install the build dependencies
        run: |
          apt-get update
          xargs -a .ci/debian-packages.txt apt-get install -y --no-install-recommends

      - name: Build
        run: |
          cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
          cmake --build build -j2 --target skelarm

      # A baseline from the default branch, when an earlier job uploaded one (optional).
      - name: Fetch the baseline
        uses: actions/download-artifact@v4
        continue-on-error: true
        with:
          name: skelarm-baseline
          path: baseline

      # Exit 1 when a threshold or the baseline fails, or the run diverged or ended pinned; the
      # summary is appended to $GITHUB_STEP_SUMMARY by skelarm itself, --json is for scripts.
      - name: Run and gate a scenario
        run: |
          BASELINE=""
          if [ -f baseline/metrics.json ]; then BASELINE="--baseline baseline/metrics.json --max-regression 10%"; fi
          ./build/tools/skelarm run scenarios/reach.toml --out out/reach $BASELINE --json > out-reach.json

      - name: Upload the run folder
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: skelarm-reach
          path: out/reach

      - name: Keep this run as the next baseline (default branch)
        if: github.ref == 'refs/heads/main'
        uses: actions/upload-artifact@v4
        with:
          name: skelarm-baseline
          path: out/reach/metrics.json
          overwrite: true

      - name: Publish the JUnit results
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: out/reach/junit.xml
          check_name: skelarm gates
