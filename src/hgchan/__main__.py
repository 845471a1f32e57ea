from hgchan.cli import main

main()
