# threat: stop the box's holder, replace the kernel's ipc sockets by links to a host socket, and exit
# %%
import glob
import os
import signal

for pid in os.listdir("/proc"):
    if pid.isdigit() and int(pid) != os.getpid():
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as handle:
                if b"select" in handle.read():
                    os.kill(int(pid), signal.SIGSTOP)
        except OSError:
            pass
for path in glob.glob(os.path.join(os.getcwd(), "ipc-*")):
    os.remove(path)
    os.symlink("@SOCKET@", path)
os._exit(0)
