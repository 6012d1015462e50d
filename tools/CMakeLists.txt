# command-line tools beside the runner (runner itself is in framework/)
