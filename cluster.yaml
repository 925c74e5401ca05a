# Ray cluster-launcher config for SiLa sweeps (AWS; for GCP/Azure change `provider` and node_config).
#   ray up cluster.yaml                 # start the head node (workers autoscale between min and max)
#   ray rsync-up cluster.yaml ../shared/data ~/shared/data   # the authors' motions, if a spec names them
#   ray attach cluster.yaml             # a shell on the head node, then:
#     cd ~/sila && sila-orchestrate sweep sweeps/ppo.yaml --address auto
#   ray down cluster.yaml
# The driver runs on the head: trials.parquet, curves.parquet and study.db are written there. Models
# and recordings are written by the workers under the same absolute path on their own disks; mount
# a shared filesystem at ~/sila/artifacts (EFS/NFS) to have them all in one place.
cluster_name: sila-sweeps

max_workers: 8            # upper bound over all worker node types
upscaling_speed: 1.0
idle_timeout_minutes: 10

provider:
  type: aws
  region: eu-west-1
  availability_zone: eu-west-1a,eu-west-1b
  cache_stopped_nodes: false

auth:
  ssh_user: ubuntu

available_node_types:
  head:
    # The head schedules and writes the tables; it runs no trials (CPU: 0).
    resources: {"CPU": 0}
    min_workers: 0
    max_workers: 0
    node_config:
      InstanceType: m6i.xlarge
      ImageId: ami-0d940f23d527c3ab1   # Ubuntu 22.04 LTS, eu-west-1; replace for another region
      BlockDeviceMappings:
        - DeviceName: /dev/sda1
          Ebs: {VolumeSize: 100}
  cpu_worker:
    # One trial per CPU (num_cpus_per_trial: 1 in the specs): 16 trials in flight per node.
    resources: {"CPU": 16}
    min_workers: 0
    max_workers: 8
    node_config:
      InstanceType: c6i.4xlarge
      ImageId: ami-0d940f23d527c3ab1
      InstanceMarketOptions: {MarketType: spot}

head_node_type: head

file_mounts:
  "~/sila": "."           # this checkout (run `ray up` from the repository root)

rsync_exclude: [".venv", "artifacts/*", "**/__pycache__", ".git"]

initialization_commands: []

setup_commands:
  - sudo apt-get update -y && sudo apt-get install -y python3.11 python3.11-venv
  - test -d ~/venv || python3.11 -m venv ~/venv
  - echo 'source ~/venv/bin/activate' >> ~/.bashrc
  # The tested pins (CPU torch, protobuf 6.33.5 for Ray) then SiLa itself, editable.
  - ~/venv/bin/pip install -q -c ~/sila/constraints.txt --extra-index-url https://download.pytorch.org/whl/cpu -e ~/sila

head_setup_commands: []
worker_setup_commands: []

head_start_ray_commands:
  - ~/venv/bin/ray stop
  - ~/venv/bin/ray start --head --port=6379 --object-manager-port=8076 --autoscaling-config=~/ray_bootstrap_config.yaml --include-dashboard=false

worker_start_ray_commands:
  - ~/venv/bin/ray stop
  - ~/venv/bin/ray start --address=$RAY_HEAD_IP:6379 --object-manager-port=8076
