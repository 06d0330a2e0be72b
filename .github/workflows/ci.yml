# Hosted CI: build the image from docker/Dockerfile and run the test suite inside it.
# (.ci/run does the same steps without a Docker engine, in a debootstrapped root file system.)
name: ci
on: [push, pull_request]
jobs:
  image:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - run: docker build -f docker/Dockerfile -t lsmpqs-yade .
      - run: docker run --rm lsmpqs-yade bash docker/smoke.sh make fracture
      - run: docker run --rm lsmpqs-yade make test
