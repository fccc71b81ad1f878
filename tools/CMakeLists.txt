# the radcal command-line tool
